#include "kt_cosserat_sim/bag_file_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string_view>
#include <vector>

namespace kt_cosserat_sim {
namespace bag {
namespace {

// Record ops of format 2.0 (rosbag/constants.h).
constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpFileHeader = 0x03;
constexpr std::uint8_t kOpIndexData = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr std::string_view kVersionLine = "#ROSBAG V2.0\n";
constexpr std::uint32_t kNanosecondsPerSecond = 1000000000;

using Fields = std::map<std::string, std::string, std::less<>>;

// The bytes of the file or of one decompressed chunk, each read checked against their end.
class Space {
 public:
  virtual ~Space() = default;
  virtual std::uint64_t size() const = 0;
  std::string read(std::uint64_t pos, std::uint64_t n, const std::string& where) const {
    if (pos > size() || n > size() - pos) {
      throw BagError(where + ": " + std::to_string(n) + " bytes at " + std::to_string(pos) + " run past the end (" +
                     std::to_string(size()) + " bytes)");
    }
    return readInside(pos, n, where);
  }

 private:
  virtual std::string readInside(std::uint64_t pos, std::uint64_t n, const std::string& where) const = 0;
};

class FileSpace : public Space {
 public:
  explicit FileSpace(const std::string& path) : in_(path, std::ios::binary) {
    if (!in_) throw BagError(path + ": cannot open the bag");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
    if (!in_) throw BagError(path + ": cannot read the bag");
  }
  std::uint64_t size() const override { return size_; }

 private:
  std::string readInside(std::uint64_t pos, std::uint64_t n, const std::string& where) const override {
    std::string bytes(n, '\0');
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(bytes.data(), static_cast<std::streamsize>(n));
    if (!in_) throw BagError(where + ": cannot read " + std::to_string(n) + " bytes at " + std::to_string(pos));
    return bytes;
  }
  mutable std::ifstream in_;
  std::uint64_t size_ = 0;
};

class MemorySpace : public Space {
 public:
  explicit MemorySpace(const std::string& bytes) : bytes_(bytes) {}
  std::uint64_t size() const override { return bytes_.size(); }

 private:
  std::string readInside(std::uint64_t pos, std::uint64_t n, const std::string&) const override {
    return bytes_.substr(pos, n);
  }
  const std::string& bytes_;
};

// Integers are little-endian on disk; rosbag reads them in its host's order, as here.
std::uint32_t uint32At(const char* p) {
  std::uint32_t value = 0;
  std::memcpy(&value, p, 4);
  return value;
}

// A header: "name=value" fields, each after its 4-byte length, filling `bytes` exactly. The last of two fields of
// one name counts, as in ros::Header.
Fields parseFields(std::string_view bytes, const std::string& where) {
  Fields fields;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 4) throw BagError(where + ": a header field's length is cut off");
    const std::uint32_t length = uint32At(bytes.data() + pos);
    pos += 4;
    if (length > bytes.size() - pos) {
      throw BagError(where + ": a header field of " + std::to_string(length) + " bytes runs past its header (" +
                     std::to_string(bytes.size() - pos) + " bytes left)");
    }
    const std::string_view field = bytes.substr(pos, length);
    pos += length;
    const std::size_t equals = field.find('=');
    if (equals == std::string_view::npos) throw BagError(where + ": a header field without '='");
    fields[std::string(field.substr(0, equals))] = std::string(field.substr(equals + 1));
  }
  return fields;
}

// A field of a fixed size (rosbag's readField: a required field of any other size is an error).
template <class T>
T fixedField(const Fields& fields, const char* name, const std::string& where) {
  const auto it = fields.find(name);
  if (it == fields.end()) throw BagError(where + ": no '" + name + "' field");
  if (it->second.size() != sizeof(T)) {
    throw BagError(where + ": the '" + name + "' field has " + std::to_string(it->second.size()) + " bytes, not " +
                   std::to_string(sizeof(T)));
  }
  T value{};
  std::memcpy(&value, it->second.data(), sizeof(T));
  return value;
}

std::string stringField(const Fields& fields, const char* name, const std::string& where) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.empty()) throw BagError(where + ": no '" + name + "' field");
  return it->second;
}

struct Record {
  Fields fields;
  std::uint64_t data_pos = 0;
  std::uint32_t data_length = 0;
  std::uint64_t end() const { return data_pos + data_length; }
};

// The record at `pos`: header length, header, data length, and data within `space`.
Record recordAt(const Space& space, std::uint64_t pos, const std::string& where) {
  const std::uint32_t header_length = uint32At(space.read(pos, 4, where).data());
  if (header_length > kMaxRecordHeaderBytes) {
    throw BagError(where + ": a record header of " + std::to_string(header_length) + " bytes (at most " +
                   std::to_string(kMaxRecordHeaderBytes) + ")");
  }
  Record record;
  record.fields = parseFields(space.read(pos + 4, header_length, where), where);
  record.data_length = uint32At(space.read(pos + 4 + header_length, 4, where).data());
  record.data_pos = pos + 8 + header_length;
  if (record.data_length > space.size() - record.data_pos) {
    throw BagError(where + ": its data of " + std::to_string(record.data_length) + " bytes runs past the end (" +
                   std::to_string(space.size() - record.data_pos) + " bytes left)");
  }
  return record;
}

std::uint8_t opOf(const Record& record, const std::string& where) {
  return fixedField<std::uint8_t>(record.fields, "op", where);
}

Record recordAt(const Space& space, std::uint64_t pos, std::uint8_t op, const std::string& where) {
  Record record = recordAt(space, pos, where);
  if (const std::uint8_t found = opOf(record, where); found != op) {
    throw BagError(where + ": a record of op " + std::to_string(found) + " where op " + std::to_string(op) +
                   " is expected");
  }
  return record;
}

void checkKnown(const std::set<std::uint32_t>& connections, std::uint32_t connection, const std::string& where) {
  if (connections.count(connection) == 0) {
    throw BagError(where + ": connection " + std::to_string(connection) + " has no connection record");
  }
}

// The output of a streaming decompressor, in a buffer that grows with what the data decompress to (never with the
// size they declare: a chunk of a few bytes may declare 16 MiB), up to `limit` + 1 bytes. `step(at, room, produced)`
// runs the decompressor once into `room` bytes at `at`; it returns true while it makes progress and wants more room.
template <class Step>
std::string growingOutput(std::size_t limit, Step step) {
  constexpr std::size_t kPiece = 64 * 1024;
  std::string out;
  while (out.size() <= limit) {
    const std::size_t done = out.size();
    out.resize(done + kPiece);
    std::size_t produced = 0;
    const bool more = step(out.data() + done, kPiece, produced);
    out.resize(done + produced);
    if (!more) break;
  }
  return out;
}

std::string decompressed(const std::string& compression, std::string data, std::uint32_t size,
                         const std::string& where) {
  if (compression == "none") {
    if (data.size() != size) {
      throw BagError(where + ": an uncompressed chunk of " + std::to_string(data.size()) + " bytes declares " +
                     std::to_string(size));
    }
    return data;
  }
  bool ended = false;
  std::string out;
  if (compression == "bz2") {
    bz_stream stream{};
    if (BZ2_bzDecompressInit(&stream, 0, 0) != BZ_OK) throw BagError(where + ": cannot start bz2");
    stream.next_in = data.data();
    stream.avail_in = static_cast<unsigned int>(data.size());
    out = growingOutput(size, [&](char* at, std::size_t room, std::size_t& produced) {
      const unsigned int input_before = stream.avail_in;
      stream.next_out = at;
      stream.avail_out = static_cast<unsigned int>(room);
      const int status = BZ2_bzDecompress(&stream);
      produced = room - stream.avail_out;
      ended = status == BZ_STREAM_END;
      return status == BZ_OK && (produced > 0 || stream.avail_in != input_before);
    });
    BZ2_bzDecompressEnd(&stream);
  } else if (compression == "lz4") {
    roslz4_stream stream{};
    stream.input_next = data.data();
    stream.input_left = static_cast<int>(data.size());
    if (roslz4_decompressStart(&stream) != ROSLZ4_OK) throw BagError(where + ": cannot start lz4");
    out = growingOutput(size, [&](char* at, std::size_t room, std::size_t& produced) {
      const int input_before = stream.input_left;
      stream.output_next = at;
      stream.output_left = static_cast<int>(room);
      const int status = roslz4_decompress(&stream);
      produced = room - static_cast<std::size_t>(stream.output_left);
      ended = status == ROSLZ4_STREAM_END;
      return status == ROSLZ4_OK && (produced > 0 || stream.input_left != input_before);
    });
    roslz4_decompressEnd(&stream);
  } else {
    throw BagError(where + ": unknown compression '" + compression + "' (none, bz2 or lz4)");
  }
  if (!ended || out.size() != size) {
    throw BagError(where + ": the " + compression + " chunk does not decompress to its declared " +
                   std::to_string(size) + " bytes");
  }
  return out;
}

struct ChunkRef {
  std::uint64_t pos = 0;
  std::size_t index_records = 0;  // rosbag reads one per distinct connection of the chunk info
};

// A chunk, its records, and the index records after it: every entry must name one of the chunk's message records,
// of the entry's connection.
void checkChunk(const Space& file, const ChunkRef& chunk, const std::set<std::uint32_t>& connections,
                const std::string& path) {
  const std::string where = path + ": the chunk at " + std::to_string(chunk.pos);
  const Record header = recordAt(file, chunk.pos, kOpChunk, where);
  const std::string compression = stringField(header.fields, "compression", where);
  const auto size = fixedField<std::uint32_t>(header.fields, "size", where);
  if (size > kMaxChunkBytes || header.data_length > kMaxChunkBytes) {
    throw BagError(where + ": " + std::to_string(std::max(size, header.data_length)) + " bytes (at most " +
                   std::to_string(kMaxChunkBytes) + ")");
  }
  const std::string data =
      decompressed(compression, file.read(header.data_pos, header.data_length, where), size, where);
  const MemorySpace records(data);
  std::map<std::uint64_t, std::uint32_t> message_connections;  // offset of each message record in the chunk
  for (std::uint64_t pos = 0; pos < data.size();) {
    const std::string at = where + ", its record at " + std::to_string(pos);
    const Record record = recordAt(records, pos, at);
    const std::uint8_t op = opOf(record, at);
    if (op != kOpMessageData && op != kOpConnection) {
      throw BagError(at + ": op " + std::to_string(op) + " in a chunk (only messages and connections)");
    }
    const auto connection = fixedField<std::uint32_t>(record.fields, "conn", at);
    checkKnown(connections, connection, at);
    if (op == kOpMessageData) {
      fixedField<std::uint64_t>(record.fields, "time", at);
      message_connections[pos] = connection;
    }
    pos = record.end();
  }
  std::uint64_t pos = header.end();
  for (std::size_t k = 0; k < chunk.index_records; ++k) {
    const std::string at = where + ", index record " + std::to_string(k + 1);
    const Record index = recordAt(file, pos, kOpIndexData, at);
    if (fixedField<std::uint32_t>(index.fields, "ver", at) != 1) throw BagError(at + ": index version is not 1");
    const auto connection = fixedField<std::uint32_t>(index.fields, "conn", at);
    checkKnown(connections, connection, at);
    const auto count = fixedField<std::uint32_t>(index.fields, "count", at);
    // rosbag reads count entries of 12 bytes whatever the data length says; each names a message of the chunk.
    if (count > message_connections.size() || index.data_length != 12ull * count) {
      throw BagError(at + ": " + std::to_string(count) + " entries in " + std::to_string(index.data_length) +
                     " bytes, for a chunk of " + std::to_string(message_connections.size()) + " messages");
    }
    const std::string entries = file.read(index.data_pos, index.data_length, at);
    for (std::uint32_t e = 0; e < count; ++e) {
      const char* entry = entries.data() + 12 * e;
      const std::uint32_t offset = uint32At(entry + 8);
      if (uint32At(entry + 4) >= kNanosecondsPerSecond) throw BagError(at + ": a time of 1e9 ns or more");
      const auto message = message_connections.find(offset);
      if (message == message_connections.end() || message->second != connection) {
        throw BagError(at + ": entry " + std::to_string(e + 1) + " (offset " + std::to_string(offset) +
                       ") is not a message record of connection " + std::to_string(connection));
      }
    }
    pos = index.end();
  }
}

}  // namespace

void checkBagFile(const std::string& path) {
  const FileSpace file(path);
  if (file.size() < kVersionLine.size() || file.read(0, kVersionLine.size(), path) != kVersionLine) {
    throw BagError(path + ": not a readable bag (its first line is not #ROSBAG V2.0: only format 2.0 is read)");
  }
  const std::string where = path + ": the file header";
  const Record header = recordAt(file, kVersionLine.size(), kOpFileHeader, where);
  if (const auto it = header.fields.find("encryptor"); it != header.fields.end() && !it->second.empty()) {
    throw BagError(path + ": an encrypted bag (" + it->second + "), not read");
  }
  const auto index_pos = fixedField<std::uint64_t>(header.fields, "index_pos", where);
  const auto connection_count = fixedField<std::uint32_t>(header.fields, "conn_count", where);
  const auto chunk_count = fixedField<std::uint32_t>(header.fields, "chunk_count", where);
  if (index_pos == 0) throw BagError(path + ": the bag has no index (an unfinished recording: rosbag reindex)");

  std::set<std::uint32_t> connections;
  std::uint64_t pos = index_pos;
  for (std::uint32_t i = 0; i < connection_count; ++i) {
    const std::string at = path + ": connection record " + std::to_string(i + 1);
    const Record record = recordAt(file, pos, kOpConnection, at);
    connections.insert(fixedField<std::uint32_t>(record.fields, "conn", at));
    stringField(record.fields, "topic", at);
    // Its data is the connection header (type, md5sum, message_definition), which rosbag parses as a header.
    if (record.data_length > kMaxConnectionHeaderBytes) {
      throw BagError(at + ": a connection header of " + std::to_string(record.data_length) + " bytes (at most " +
                     std::to_string(kMaxConnectionHeaderBytes) + ")");
    }
    parseFields(file.read(record.data_pos, record.data_length, at), at);
    pos = record.end();
  }
  std::vector<ChunkRef> chunks;
  for (std::uint32_t i = 0; i < chunk_count; ++i) {
    const std::string at = path + ": chunk info record " + std::to_string(i + 1);
    const Record record = recordAt(file, pos, kOpChunkInfo, at);
    if (fixedField<std::uint32_t>(record.fields, "ver", at) != 1) throw BagError(at + ": chunk info version is not 1");
    ChunkRef chunk;
    chunk.pos = fixedField<std::uint64_t>(record.fields, "chunk_pos", at);
    fixedField<std::uint64_t>(record.fields, "start_time", at);
    fixedField<std::uint64_t>(record.fields, "end_time", at);
    const auto count = fixedField<std::uint32_t>(record.fields, "count", at);
    if (record.data_length != 8ull * count) {
      throw BagError(at + ": " + std::to_string(count) + " connections in " + std::to_string(record.data_length) +
                     " bytes");
    }
    const std::string counts = file.read(record.data_pos, record.data_length, at);
    std::set<std::uint32_t> chunk_connections;
    for (std::uint32_t c = 0; c < count; ++c) chunk_connections.insert(uint32At(counts.data() + 8 * c));
    chunk.index_records = chunk_connections.size();
    chunks.push_back(chunk);
    pos = record.end();
  }
  for (const ChunkRef& chunk : chunks) checkChunk(file, chunk, connections, path);
}

}  // namespace bag
}  // namespace kt_cosserat_sim
