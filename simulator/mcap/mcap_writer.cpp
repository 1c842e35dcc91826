#include "simulator/mcap/mcap_writer.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

namespace fleet::recording {

namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Opcode : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

// Little-endian fields (the machine's order: x86-64 and arm64 are little endian).
template <class T>
void Put(std::string& out, T value) {
  static_assert(std::is_integral_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}
void PutString(std::string& out, const std::string& s) {
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}
std::string Record(Opcode op, const std::string& body) {
  std::string out;
  out.reserve(9 + body.size());
  Put<std::uint8_t>(out, op);
  Put<std::uint64_t>(out, body.size());
  out += body;
  return out;
}
std::uint32_t Crc32(const std::string& bytes) {
  return static_cast<std::uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& file, Compression compression, std::size_t chunk_size,
                       std::string library)
    : path_(file.string()), compression_(compression), chunk_size_(chunk_size) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot create " + path_ + ": " + std::strerror(errno));
  Emit(std::string(kMagic, sizeof kMagic));
  std::string header;
  PutString(header, "");  // no well-known profile: the fleet's own IDL types
  PutString(header, library);
  Emit(Record(kHeader, header));
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (...) {  // a destructor does not throw; Close() called before reports it
  }
}

void McapWriter::Emit(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  offset_ += bytes.size();
}

std::uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  const std::uint16_t id = next_schema_++;
  std::string body;
  Put<std::uint16_t>(body, id);
  PutString(body, name);
  PutString(body, encoding);
  PutString(body, data);
  const std::string record = Record(kSchema, body);
  schemas_ += record;
  Emit(record);
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  const std::uint16_t id = next_channel_++;
  std::string body;
  Put<std::uint16_t>(body, id);
  Put<std::uint16_t>(body, schema);
  PutString(body, topic);
  PutString(body, message_encoding);
  std::string entries;
  for (const auto& [key, value] : metadata) {
    PutString(entries, key);
    PutString(entries, value);
  }
  Put<std::uint32_t>(body, static_cast<std::uint32_t>(entries.size()));
  body += entries;
  const std::string record = Record(kChannel, body);
  channels_ += record;
  Emit(record);
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::Write(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, const void* data,
                       std::size_t size) {
  if (closed_) throw std::runtime_error(path_ + ": a message after Close");
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel].emplace_back(log_time, chunk_.size());
  std::string body;
  body.reserve(22 + size);
  Put<std::uint16_t>(body, channel);
  Put<std::uint32_t>(body, sequence_[channel]++);
  Put<std::uint64_t>(body, log_time);
  Put<std::uint64_t>(body, publish_time);
  body.append(static_cast<const char*>(data), size);
  chunk_ += Record(kMessage, body);
  first_time_ = message_count_ == 0 ? log_time : std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= chunk_size_) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  std::string compressed;
  const char* name = "";
  if (compression_ == Compression::kZstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(path_ + ": zstd: " + ZSTD_getErrorName(n));
    compressed.resize(n);
    name = "zstd";
  } else if (compression_ == Compression::kLz4) {
    compressed.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(path_ + ": lz4: " + LZ4F_getErrorName(n));
    compressed.resize(n);
    name = "lz4";
  } else {
    compressed = chunk_;
  }
  ChunkIndex index{};
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = offset_;
  index.compressed_size = compressed.size();
  index.uncompressed_size = chunk_.size();
  std::string body;
  Put<std::uint64_t>(body, chunk_start_);
  Put<std::uint64_t>(body, chunk_end_);
  Put<std::uint64_t>(body, chunk_.size());
  Put<std::uint32_t>(body, Crc32(chunk_));
  PutString(body, name);
  Put<std::uint64_t>(body, compressed.size());
  body += compressed;
  const std::string record = Record(kChunk, body);
  Emit(record);
  index.length = record.size();
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string mi;
    Put<std::uint16_t>(mi, channel);
    Put<std::uint32_t>(mi, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) {
      Put<std::uint64_t>(mi, time);
      Put<std::uint64_t>(mi, at);
    }
    index.message_index_offsets[channel] = offset_;
    Emit(Record(kMessageIndex, mi));
  }
  index.message_index_length = offset_ - indexes_start;
  chunks_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::Close() {
  if (closed_ || file_ == nullptr) return;
  closed_ = true;
  FlushChunk();
  std::string data_end;
  Put<std::uint32_t>(data_end, 0);  // no data-section CRC
  Emit(Record(kDataEnd, data_end));
  // The summary: a group per record kind, then where each group lies.
  const std::uint64_t summary_start = offset_;
  std::vector<std::tuple<Opcode, std::uint64_t, std::uint64_t>> groups;
  const auto group = [&](Opcode op, const std::string& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    Emit(records);
    groups.emplace_back(op, start, offset_ - start);
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string statistics;
  Put<std::uint64_t>(statistics, message_count_);
  Put<std::uint16_t>(statistics, static_cast<std::uint16_t>(next_schema_ - 1));
  Put<std::uint32_t>(statistics, next_channel_);
  Put<std::uint32_t>(statistics, 0);  // attachments
  Put<std::uint32_t>(statistics, 0);  // metadata
  Put<std::uint32_t>(statistics, static_cast<std::uint32_t>(chunks_.size()));
  Put<std::uint64_t>(statistics, first_time_);
  Put<std::uint64_t>(statistics, last_time_);
  std::string counts;
  for (const auto& [channel, count] : channel_counts_) {
    Put<std::uint16_t>(counts, channel);
    Put<std::uint64_t>(counts, count);
  }
  Put<std::uint32_t>(statistics, static_cast<std::uint32_t>(counts.size()));
  statistics += counts;
  group(kStatistics, Record(kStatistics, statistics));
  std::string chunk_indexes;
  for (const ChunkIndex& c : chunks_) {
    std::string body;
    Put<std::uint64_t>(body, c.start_time);
    Put<std::uint64_t>(body, c.end_time);
    Put<std::uint64_t>(body, c.offset);
    Put<std::uint64_t>(body, c.length);
    std::string offsets;
    for (const auto& [channel, at] : c.message_index_offsets) {
      Put<std::uint16_t>(offsets, channel);
      Put<std::uint64_t>(offsets, at);
    }
    Put<std::uint32_t>(body, static_cast<std::uint32_t>(offsets.size()));
    body += offsets;
    Put<std::uint64_t>(body, c.message_index_length);
    PutString(body, compression_ == Compression::kZstd ? "zstd" : compression_ == Compression::kLz4 ? "lz4" : "");
    Put<std::uint64_t>(body, c.compressed_size);
    Put<std::uint64_t>(body, c.uncompressed_size);
    chunk_indexes += Record(kChunkIndex, body);
  }
  group(kChunkIndex, chunk_indexes);
  const std::uint64_t offsets_start = offset_;
  for (const auto& [op, start, length] : groups) {
    std::string body;
    Put<std::uint8_t>(body, op);
    Put<std::uint64_t>(body, start);
    Put<std::uint64_t>(body, length);
    Emit(Record(kSummaryOffset, body));
  }
  std::string footer;
  Put<std::uint64_t>(footer, summary_start);
  Put<std::uint64_t>(footer, offsets_start);
  Put<std::uint32_t>(footer, 0);  // no summary CRC
  Emit(Record(kFooter, footer));
  Emit(std::string(kMagic, sizeof kMagic));
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw std::runtime_error("cannot close " + path_ + ": " + std::strerror(errno));
}

}  // namespace fleet::recording
