#pragma once
/// An MCAP file writer (https://mcap.dev/spec, format version 0), no DDS: schemas, channels and
/// messages into zstd- or lz4-compressed chunks (Debian's libzstd, liblz4), each followed by its
/// message indexes, then the summary (schemas, channels, statistics, chunk indexes) with its
/// offsets and the footer, so that readers can seek (Foxglove, Lichtblick, the mcap CLI).
/// Records are little endian; chunk CRCs are CRC-32 (zlib). Not thread-safe: one writer thread.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fleet::recording {

class McapWriter {
 public:
  enum class Compression { kNone, kZstd, kLz4 };

  /// Creates `file` (throws std::runtime_error naming it when it cannot). A chunk is closed once
  /// it holds `chunk_size` bytes of records.
  explicit McapWriter(const std::filesystem::path& file, Compression compression = Compression::kZstd,
                      std::size_t chunk_size = 1 << 20, std::string library = "fleet");
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (e.g. name "fleet::SimTruth", encoding "omgidl", data the IDL text); its id (≥ 1).
  std::uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A channel on `topic` whose messages are `message_encoding` ("cdr", "json") of `schema`.
  std::uint16_t AddChannel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message; log_time and publish_time in ns.
  void Write(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, const void* data,
             std::size_t size);
  /// Closes the last chunk and writes the summary and footer (the destructor does it too; throws
  /// std::runtime_error on a write error).
  void Close();

  std::uint64_t message_count() const { return message_count_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length, message_index_length, compressed_size, uncompressed_size;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  };
  void FlushChunk();
  void Emit(const std::string& bytes);

  std::FILE* file_ = nullptr;
  std::string path_;
  Compression compression_;
  std::size_t chunk_size_;
  std::uint64_t offset_ = 0;
  std::string schemas_, channels_;  // their records, again for the summary
  std::uint16_t next_schema_ = 1, next_channel_ = 0;
  std::string chunk_;               // the open chunk's records, uncompressed
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // channel → (time, offset)
  std::vector<ChunkIndex> chunks_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  bool closed_ = false;
};

}  // namespace fleet::recording
