// The MCAP writer (simulator/mcap/mcap_writer.hpp), read back by a walk over its records written
// here from the specification (mcap.dev/spec), not by the writer's code: the magic at both ends,
// the footer's summary offsets, every chunk decompressed (zstd, lz4, none) with its CRC, and each
// message where the chunk's message index says it is. mp_mcap reads a real run with Foxglove's
// own reader.
#include "simulator/mcap/mcap_writer.hpp"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

namespace fleet::recording {
namespace {

template <class T>
T Get(const std::string& b, std::size_t& at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}
std::string GetString(const std::string& b, std::size_t& at) {
  const auto n = Get<std::uint32_t>(b, at);
  std::string s = b.substr(at, n);
  at += n;
  return s;
}

struct Read {
  std::map<std::uint16_t, std::string> topics;      // channel → topic
  std::map<std::uint16_t, int> messages;            // channel → messages found in chunks
  std::map<std::uint16_t, int> indexed;             // channel → message index entries that hit a message
  std::string last_payload;
  int chunks = 0;
  std::uint64_t statistics_count = 0;
};

// Decompresses a chunk's records.
std::string Decompress(const std::string& compression, const std::string& data, std::uint64_t size) {
  std::string out(size, '\0');
  if (compression.empty()) return data;
  if (compression == "zstd") {
    EXPECT_EQ(ZSTD_decompress(out.data(), out.size(), data.data(), data.size()), size);
  } else if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
    std::size_t dst = out.size(), src = data.size();
    LZ4F_decompress(ctx, out.data(), &dst, data.data(), &src, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    EXPECT_EQ(dst, size);
  } else {
    ADD_FAILURE() << "compression " << compression;
  }
  return out;
}

Read Walk(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string magic("\x89MCAP0\r\n", 8);
  EXPECT_EQ(b.substr(0, 8), magic);
  EXPECT_EQ(b.substr(b.size() - 8), magic);
  Read r;
  // The footer: the last record before the magic (opcode 0x02, 20 bytes).
  std::size_t at = b.size() - 8 - 29;
  EXPECT_EQ(static_cast<unsigned char>(b[at]), 0x02);
  at += 9;
  const auto summary_start = Get<std::uint64_t>(b, at);
  const auto offsets_start = Get<std::uint64_t>(b, at);
  EXPECT_GT(summary_start, 8u);
  EXPECT_GT(offsets_start, summary_start);
  at = 8;
  while (at < b.size() - 8) {
    const auto op = static_cast<unsigned char>(b[at]);
    std::size_t p = at + 1;
    const auto length = Get<std::uint64_t>(b, p);
    const std::size_t body = p, end = p + length;
    if (op == 0x04) {  // channel
      const auto id = Get<std::uint16_t>(b, p);
      Get<std::uint16_t>(b, p);
      r.topics[id] = GetString(b, p);
    } else if (op == 0x06 && at < summary_start) {  // chunk
      ++r.chunks;
      Get<std::uint64_t>(b, p);
      Get<std::uint64_t>(b, p);
      const auto size = Get<std::uint64_t>(b, p);
      const auto crc = Get<std::uint32_t>(b, p);
      const std::string compression = GetString(b, p);
      const auto n = Get<std::uint64_t>(b, p);
      const std::string records = Decompress(compression, b.substr(p, n), size);
      EXPECT_EQ(crc32(0L, reinterpret_cast<const Bytef*>(records.data()), static_cast<uInt>(records.size())), crc);
      // The message indexes that follow the chunk point into its records.
      std::size_t q = end;
      while (q < b.size() && static_cast<unsigned char>(b[q]) == 0x07) {
        std::size_t m = q + 1;
        const auto l = Get<std::uint64_t>(b, m);
        const auto channel = Get<std::uint16_t>(b, m);
        const auto bytes = Get<std::uint32_t>(b, m);
        for (std::uint32_t k = 0; k < bytes / 16; ++k) {
          Get<std::uint64_t>(b, m);
          const auto offset = Get<std::uint64_t>(b, m);
          std::size_t x = offset;
          if (static_cast<unsigned char>(records[x]) == 0x05) {
            x += 9;
            if (Get<std::uint16_t>(records, x) == channel) ++r.indexed[channel];
          }
        }
        q += 9 + l;
      }
      for (std::size_t x = 0; x < records.size();) {
        const auto rop = static_cast<unsigned char>(records[x]);
        std::size_t y = x + 1;
        const auto rl = Get<std::uint64_t>(records, y);
        if (rop == 0x05) {
          std::size_t z = y;
          const auto channel = Get<std::uint16_t>(records, z);
          ++r.messages[channel];
          r.last_payload = records.substr(y + 22, rl - 22);
        }
        x = y + rl;
      }
    } else if (op == 0x0B) {  // statistics
      r.statistics_count = Get<std::uint64_t>(b, p);
    }
    (void)body;
    at = end;
  }
  return r;
}

class McapWriterTest : public ::testing::TestWithParam<McapWriter::Compression> {};

TEST_P(McapWriterTest, WhatIsWrittenReadsBackAsTheSpecificationSays) {
  const auto file = std::filesystem::temp_directory_path() / ("mcap_writer_test_" + std::to_string(static_cast<int>(GetParam())) + ".mcap");
  {
    McapWriter w(file, GetParam(), 4096);  // small chunks: several of them
    const auto schema = w.AddSchema("fleet::Event", "omgidl", "module fleet { struct Event { double t; }; };");
    const auto a = w.AddChannel(schema, "fleet/event", "cdr", {{"mission", "test"}});
    const auto b = w.AddChannel(w.AddSchema("x", "jsonschema", "{}"), "/scene", "json");
    for (int k = 0; k < 500; ++k) {
      const std::string payload = "message " + std::to_string(k);
      w.Write(k % 3 == 0 ? b : a, 1000u * static_cast<std::uint64_t>(k), 0, payload.data(), payload.size());
    }
    EXPECT_EQ(w.message_count(), 500u);
    w.Close();
  }
  const Read r = Walk(file);
  EXPECT_EQ(r.topics.at(0), "fleet/event");
  EXPECT_EQ(r.topics.at(1), "/scene");
  EXPECT_GT(r.chunks, 1);
  EXPECT_EQ(r.messages.at(0) + r.messages.at(1), 500);
  EXPECT_EQ(r.messages.at(1), 167);
  EXPECT_EQ(r.indexed.at(0), r.messages.at(0));  // every message where its index says
  EXPECT_EQ(r.indexed.at(1), r.messages.at(1));
  EXPECT_EQ(r.statistics_count, 500u);
  EXPECT_EQ(r.last_payload, "message 499");
  std::filesystem::remove(file);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapWriterTest,
                         ::testing::Values(McapWriter::Compression::kZstd, McapWriter::Compression::kLz4,
                                           McapWriter::Compression::kNone));

TEST(McapWriterTest, AFileThatCannotBeMadeIsNamed) {
  try {
    McapWriter w("/nonexistent-dir/run.mcap");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/run.mcap"), std::string::npos);
  }
}

}  // namespace
}  // namespace fleet::recording
