// The checked bag input (bag_file_check.hpp, bag_messages.hpp) on bags written here by rosbag and then patched: each
// crafted length is refused before it is allocated, naming its record or its topic, message and field; every byte
// of a small bag set to another value is refused or read by rosbag without a crash; a good bag reads as written.
#include "kt_cosserat_sim/bag_file_check.hpp"
#include "kt_cosserat_sim/bag_messages.hpp"

#include "kt_common/testing/file_patch.hpp"

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>

namespace kt_cosserat_sim {
namespace bag {
namespace {


class BagInput : public ::testing::Test {
 protected:
  void SetUp() override {
    char directory[] = "/tmp/test_bag_input.XXXXXX";
    ASSERT_NE(nullptr, mkdtemp(directory));
    dir_ = directory;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

sensor_msgs::JointState jointState(int k) {
  sensor_msgs::JointState state;
  state.name = {"tendon1", "tendon2", "tendon3", "tendon4"};
  state.effort = {1.0 + k, 2.0, 3.0, 4.0};
  return state;
}

kt_msgs::LimbState limbState(int k) {
  kt_msgs::LimbState state;
  state.header.frame_id = "limb_base";
  state.tip_pose.position.x = 0.5 + 0.01 * k;
  state.tip_pose.orientation.w = 1.0;
  state.backbone.resize(3);
  state.backbone[2].x = 0.5 + 0.01 * k;
  state.converged = true;
  state.message = "ok";
  return state;
}

// `messages` of each type the workspace reads, on five topics.
std::string writeSmallBag(const std::string& path, rosbag::CompressionType compression, int messages = 3) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  for (int k = 0; k < messages; ++k) {
    const ros::Time t(1 + k, 0);
    bag.write("/kt/tendon_states", t, jointState(k));
    bag.write("/kt/limb_state", t, limbState(k));
    kt_msgs::TendonForces command;
    command.tension = {1.0 + k, 0.0, 0.0, 0.0};
    bag.write("/kt/tendon_command", t, command);
    geometry_msgs::PoseStamped pose;
    pose.header.frame_id = "world";
    pose.pose.position.x = 0.6;
    bag.write("/kt/mocap/tip", t, pose);
    geometry_msgs::PointStamped goal;
    goal.point.x = 0.55;
    bag.write("/kt/goal", t, goal);
  }
  bag.close();
  return path;
}

// checkBagFile, then every message read by type: the number read per topic. Throws BagError.
std::map<std::string, int> readAll(const std::string& path) {
  checkBagFile(path);
  std::map<std::string, int> counts;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  for (const rosbag::MessageInstance& m : view) {
    const std::string where = path + ": " + m.getTopic() + " message " + std::to_string(counts[m.getTopic()] + 1);
    const bool read = readMessage<sensor_msgs::JointState>(m, where) || readMessage<kt_msgs::LimbState>(m, where) ||
                      readMessage<kt_msgs::TendonForces>(m, where) ||
                      readMessage<geometry_msgs::PoseStamped>(m, where) ||
                      readMessage<geometry_msgs::PointStamped>(m, where);
    if (read) ++counts[m.getTopic()];
  }
  return counts;
}

std::string errorOf(const std::string& path) {
  try {
    readAll(path);
  } catch (const BagError& e) {
    return e.what();
  }
  return "(accepted)";
}

const std::map<std::string, int> kAllRead = {
    {"/kt/goal", 3}, {"/kt/limb_state", 3}, {"/kt/mocap/tip", 3}, {"/kt/tendon_command", 3}, {"/kt/tendon_states", 3}};

TEST_F(BagInput, BagsOfEachCompressionAreReadAsWritten) {
  for (const auto compression :
       {rosbag::compression::Uncompressed, rosbag::compression::BZ2, rosbag::compression::LZ4}) {
    const std::string bag = writeSmallBag(path("small.bag"), compression);
    EXPECT_EQ(kAllRead, readAll(bag));
    rosbag::Bag reader(bag, rosbag::bagmode::Read);
    rosbag::View view(reader, rosbag::TopicQuery("/kt/limb_state"));
    int k = 0;
    for (const rosbag::MessageInstance& m : view) {
      const auto state = readMessage<kt_msgs::LimbState>(m, "limb_state");
      ASSERT_TRUE(state);
      EXPECT_EQ(limbState(k).backbone, state->backbone);
      EXPECT_EQ("ok", state->message);
      EXPECT_FALSE(readMessage<sensor_msgs::JointState>(m, "limb_state")) << "another type is not read";
      ++k;
    }
    EXPECT_EQ(3, k);
  }
}

// The length prefixes of the messages: crafted counts are refused by their bound or by the bytes left, before roscpp
// would allocate them (effort[] of 2^29 + 1 made it allocate 4 GiB and then read the rest of the message wrongly).
TEST_F(BagInput, MessageLengthsAreBoundedBeforeAllocation) {
  const std::string good = writeSmallBag(path("good.bag"), rosbag::compression::Uncompressed);
  const std::string effort_count = "tendon4" + kt_common::uint32Bytes(0) + kt_common::uint32Bytes(0) + kt_common::uint32Bytes(4);
  const std::string names = kt_common::uint32Bytes(4) + kt_common::uint32Bytes(7) + "tendon1";
  const std::string backbone = kt_common::uint32Bytes(3) + std::string(24, '\0');  // the three points, first at 0
  const std::string frame = kt_common::uint32Bytes(9) + "limb_base";
  const struct {
    std::string from, to, error;
  } cases[] = {
      {effort_count, effort_count.substr(0, 15) + kt_common::uint32Bytes((1u << 29) + 1),
       "/kt/tendon_states message 1: effort[] has 536870913 elements; at most 1024 are read"},
      {effort_count, effort_count.substr(0, 15) + kt_common::uint32Bytes(1000),
       "/kt/tendon_states message 1: effort[] has 1000 elements of at least 8 bytes, and 32 bytes are left"},
      {effort_count, effort_count.substr(0, 15) + kt_common::uint32Bytes(3),
       "/kt/tendon_states message 1: 8 bytes after the last field"},
      {names, kt_common::uint32Bytes(20000000) + names.substr(4),
       "/kt/tendon_states message 1: name[] has 20000000 elements; at most 1024 are read"},
      {backbone, kt_common::uint32Bytes(10000000) + backbone.substr(4),
       "/kt/limb_state message 1: backbone[] has 10000000 elements; at most 200000 are read"},
      // 24 * 178956971 wraps to 8 bytes in uint32 arithmetic.
      {backbone, kt_common::uint32Bytes(178956971) + backbone.substr(4),
       "/kt/limb_state message 1: backbone[] has 178956971 elements; at most"},
      {backbone, kt_common::uint32Bytes(5000) + backbone.substr(4),
       "/kt/limb_state message 1: backbone[] has 5000 elements of at least 24 bytes"},
      {frame, kt_common::uint32Bytes(0x80000000u) + "limb_base",
       "/kt/limb_state message 1: header.frame_id has 2147483648 bytes, and"},
  };
  for (const auto& c : cases) {
    const std::string crafted = path("crafted.bag");
    kt_common::writePatchedCopy(good, crafted, c.from, c.to);
    EXPECT_NE(std::string::npos, errorOf(crafted).find(crafted + ": " + c.error)) << errorOf(crafted);
    EXPECT_EQ(kAllRead, readAll(good)) << "after " << c.error;
  }
}

// Offsets into the bag, found from the field names rosbag writes (its headers are sorted by field name).
std::size_t fieldValue(const std::string& bytes, const std::string& field, std::size_t from = 0) {
  const std::size_t at = bytes.find(field, from);
  EXPECT_NE(std::string::npos, at) << field;
  return at + field.size();
}

// The bag's own records: crafted lengths, sizes, offsets and ids are refused before rosbag reads them.
TEST_F(BagInput, CraftedRecordsAreRefusedBeforeRosbagReadsThem) {
  const std::string good = writeSmallBag(path("good.bag"), rosbag::compression::Uncompressed);
  const std::string lz4 = writeSmallBag(path("lz4.bag"), rosbag::compression::LZ4);
  const std::string bytes = kt_common::readBytes(good);
  // The chunk record: its header length is the uint32 before its first field, "compression=".
  const std::size_t chunk_header = fieldValue(bytes, "compression=none") - 16 - 8;
  const std::size_t chunk_size = fieldValue(bytes, "size=", chunk_header);
  // The first index record after the chunk: fields conn (13 bytes with its length), count (14), op (8: "op=" 4),
  // ver; then the data length and the entries (sec, nsec, offset).
  const std::size_t index_op = fieldValue(bytes, std::string("op=\x04", 4));
  const std::size_t index_conn = index_op - 8 - 14 - 4;
  const std::size_t first_entry = fieldValue(bytes, "ver=", index_op) + 4 + 4;
  struct Case {
    std::string name, bag;
    std::size_t at;
    std::string value, error;
  };
  const std::string lz4_bytes = kt_common::readBytes(lz4);
  const std::vector<Case> cases = {
      {"record header length", good, chunk_header, kt_common::uint32Bytes(0x7fffffff), "a record header of 2147483647 bytes"},
      {"chunk size", good, chunk_size, kt_common::uint32Bytes(0xfffffff0u), "the chunk at"},
      {"lz4 chunk size", lz4, fieldValue(lz4_bytes, "size=", fieldValue(lz4_bytes, "compression=lz4")),
       kt_common::uint32Bytes(1 << 20), "does not decompress to its declared 1048576 bytes"},
      {"index entry offset", good, first_entry + 8, kt_common::uint32Bytes(100000), "is not a message record of connection"},
      {"index connection", good, index_conn, kt_common::uint32Bytes(77), "connection 77 has no connection record"},
      {"index time", good, first_entry + 4, kt_common::uint32Bytes(1000000000), "a time of 1e9 ns or more"},
      {"index count", good, index_op - 4 - 8, kt_common::uint32Bytes(0x7fffffff), "2147483647 entries"},
      {"header field length", good, chunk_header + 4, kt_common::uint32Bytes(5000), "runs past its header"},
      {"version", good, 9, "1.2\n", "not a readable bag (its first line is not #ROSBAG V2.0"},
  };
  for (const Case& c : cases) {
    std::string crafted = kt_common::readBytes(c.bag);
    crafted.replace(c.at, c.value.size(), c.value);
    kt_common::writeBytes(path("crafted.bag"), crafted);
    EXPECT_NE(std::string::npos, errorOf(path("crafted.bag")).find(c.error))
        << c.name << ": " << errorOf(path("crafted.bag"));
  }
  kt_common::writeBytes(path("cut.bag"), bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(std::string::npos, errorOf(path("cut.bag")).find("run past the end")) << errorOf(path("cut.bag"));
  EXPECT_EQ(kAllRead, readAll(good));
  EXPECT_EQ(kAllRead, readAll(lz4));
}

// Each byte after the file header's padding, but those of the message definitions (text that rosbag only copies),
// set to 0xff (even offsets) or to its value + 1 (odd offsets): rosbag reads whatever checkBagFile accepts, every
// message of it checked (a crash or an exception other than rosbag's and BagError ends the test).
TEST_F(BagInput, EveryByteChangedIsRefusedOrReadWithoutACrash) {
  const std::string good = writeSmallBag(path("good.bag"), rosbag::compression::Uncompressed, 1);
  const std::map<std::string, int> one_each = readAll(good);
  ASSERT_EQ(5u, one_each.size());
  const std::string bytes = kt_common::readBytes(good);
  std::vector<bool> definition(bytes.size(), false);
  const std::string field = "message_definition=";
  for (std::size_t at = bytes.find(field); at != std::string::npos; at = bytes.find(field, at + 1)) {
    std::uint32_t length = 0;  // of the whole field, "message_definition=..."
    std::memcpy(&length, bytes.data() + at - 4, 4);
    std::fill(definition.begin() + at + field.size(), definition.begin() + at + length, true);
  }
  const std::size_t padding_end = 13 + 4096;  // rosbag pads the file header record to 4096 bytes
  int refused = 0, read = 0;
  for (std::size_t at = padding_end; at < bytes.size(); ++at) {
    if (definition[at]) continue;
    std::string crafted = bytes;
    crafted[at] = at % 2 == 0 && bytes[at] != static_cast<char>(0xff) ? static_cast<char>(0xff)
                                                                      : static_cast<char>(bytes[at] + 1);
    kt_common::writeBytes(path("crafted.bag"), crafted);
    try {
      readAll(path("crafted.bag"));
      ++read;
    } catch (const BagError&) {
      ++refused;
    } catch (const rosbag::BagException&) {
      ++refused;  // rosbag's own refusals after the checks (e.g. a "topic" field renamed)
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(read, 0);  // e.g. a changed tension or stamp
  EXPECT_EQ(one_each, readAll(good));
}

}  // namespace
}  // namespace bag
}  // namespace kt_cosserat_sim
