// output_file.hpp: the tools' file-writing rules. Existing files only with force, never a device, FIFO, directory,
// symbolic link, one of the inputs or another output; missing folders; a failed write (an exception in the producer,
// RLIMIT_FSIZE) leaves the old file intact and no temporary behind; a good write still works after every refusal.
#include "kt_common/output_file.hpp"
#include "kt_common/testing/run_process.hpp"

#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>


namespace {

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char directory[] = "/tmp/test_output_file.XXXXXX";
    ASSERT_NE(nullptr, mkdtemp(directory));
    dir_ = directory;
  }
  void TearDown() override { kt_common::runProcess("rm -rf '" + dir_ + "'", ""); }

  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  // The names in the folder: a leftover temporary would show here.
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    if (DIR* d = opendir(dir_.c_str())) {
      while (const dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name != "." && name != "..") names.push_back(name);
      }
      closedir(d);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string refusal(const kt_common::OutputTarget& target) {
    try {
      kt_common::writeOutputBytes(target, "new");
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  void expectGoodWriteStillWorks() {
    kt_common::writeOutputBytes({path("good.txt"), true, {}, false}, "good");
    EXPECT_EQ("good", kt_common::readWholeFile(path("good.txt")));
  }

  std::string dir_;
};

}  // namespace

TEST_F(OutputFileTest, WritesANewFileWithTheUsualMode) {
  kt_common::writeOutputBytes({path("a.txt"), false, {}, false}, "hello");
  EXPECT_EQ("hello", kt_common::readWholeFile(path("a.txt")));
  struct stat s {};
  ASSERT_EQ(0, stat(path("a.txt").c_str(), &s));
  const mode_t mask = umask(0);
  umask(mask);
  EXPECT_EQ(0666 & ~mask, s.st_mode & 0777);
  EXPECT_EQ(std::vector<std::string>{"a.txt"}, entries());
}

TEST_F(OutputFileTest, RefusesAnExistingFileWithoutForceAndReplacesItWithForce) {
  std::ofstream(path("a.txt")) << "old";
  const kt_common::OutputTarget keep{path("a.txt"), false, {}, false};
  ASSERT_TRUE(kt_common::outputProblem(keep));
  EXPECT_NE(std::string::npos, kt_common::outputProblem(keep)->find("exists (use --force to replace it)"));
  EXPECT_NE(std::string::npos, refusal(keep).find("exists")) << refusal(keep);
  EXPECT_EQ("old", kt_common::readWholeFile(path("a.txt")));
  kt_common::writeOutputBytes({path("a.txt"), true, {}, false}, "new");
  EXPECT_EQ("new", kt_common::readWholeFile(path("a.txt")));
  EXPECT_EQ(std::vector<std::string>{"a.txt"}, entries());
}

TEST_F(OutputFileTest, RefusesADeviceEvenWithForceAndLeavesItADevice) {
  const std::string device = kt_common::characterDeviceIn(dir_);
  const std::string problem = refusal({device, true, {}, false});
  EXPECT_NE(std::string::npos, problem.find("is a character device, not a regular file")) << problem;
  EXPECT_TRUE(kt_common::isCharacterDevice(device));
  const std::string null_problem = refusal({"/dev/null", true, {}, false});
  EXPECT_NE(std::string::npos, null_problem.find("character device")) << null_problem;
  EXPECT_TRUE(kt_common::isCharacterDevice("/dev/null"));
  expectGoodWriteStillWorks();
}

TEST_F(OutputFileTest, RefusesAFifoADirectoryAndALinkToADevice) {
  ASSERT_EQ(0, mkfifo(path("fifo").c_str(), 0644));
  EXPECT_NE(std::string::npos, refusal({path("fifo"), true, {}, false}).find("is a FIFO"));  // and does not block
  ASSERT_EQ(0, mkdir(path("folder").c_str(), 0755));
  EXPECT_NE(std::string::npos, refusal({path("folder"), true, {}, false}).find("is a directory"));
  ASSERT_EQ(0, symlink("/dev/full", path("link").c_str()));
  EXPECT_NE(std::string::npos, refusal({path("link"), true, {}, false}).find("is a symbolic link"));
  struct stat s {};
  ASSERT_EQ(0, lstat(path("link").c_str(), &s));
  EXPECT_TRUE(S_ISLNK(s.st_mode));
  expectGoodWriteStillWorks();
}

TEST_F(OutputFileTest, RefusesAnInputByPathByHardLinkAndBySymlinkEvenWithForce) {
  std::ofstream(path("input.bag")) << "precious";
  ASSERT_EQ(0, link(path("input.bag").c_str(), path("hard").c_str()));
  ASSERT_EQ(0, symlink(path("input.bag").c_str(), path("soft").c_str()));
  const std::vector<std::string> inputs = {path("input.bag")};
  for (const std::string& target : {path("input.bag"), path("hard"), path("soft"), dir_ + "/./input.bag"}) {
    const std::string problem = refusal({target, true, inputs, false});
    EXPECT_NE(std::string::npos, problem.find("is the input")) << target << ": " << problem;
  }
  EXPECT_EQ("precious", kt_common::readWholeFile(path("input.bag")));
  expectGoodWriteStillWorks();
}

// A link at the target is neither written through nor replaced, even with force; a link at a name a writer
// might have used for its temporary (PATH.tmp) is never written through: the temporary's name is made anew.
TEST_F(OutputFileTest, NeverWritesThroughOrReplacesASymbolicLink) {
  std::ofstream(path("victim.txt")) << "precious";
  ASSERT_EQ(0, symlink(path("victim.txt").c_str(), path("link.txt").c_str()));
  ASSERT_EQ(0, symlink(path("nowhere").c_str(), path("dangling.txt").c_str()));
  for (const std::string& link : {path("link.txt"), path("dangling.txt")}) {
    for (const bool force : {false, true}) {
      const std::string problem = refusal({link, force, {}, false});
      EXPECT_NE(std::string::npos, problem.find("is a symbolic link; refusing")) << link << ": " << problem;
      struct stat s {};
      ASSERT_EQ(0, lstat(link.c_str(), &s));
      EXPECT_TRUE(S_ISLNK(s.st_mode)) << link;
    }
  }
  EXPECT_FALSE(std::ifstream(path("nowhere")).good());
  ASSERT_EQ(0, symlink(path("victim.txt").c_str(), path("out.txt.tmp").c_str()));
  kt_common::writeOutputBytes({path("out.txt"), false, {}, false}, "new");
  EXPECT_EQ("new", kt_common::readWholeFile(path("out.txt")));
  EXPECT_EQ("precious", kt_common::readWholeFile(path("victim.txt")));
  struct stat s {};
  ASSERT_EQ(0, lstat(path("out.txt").c_str(), &s));
  EXPECT_TRUE(S_ISREG(s.st_mode));
  EXPECT_EQ((std::vector<std::string>{"dangling.txt", "link.txt", "out.txt", "out.txt.tmp", "victim.txt"}), entries());
  expectGoodWriteStillWorks();
}

// Two outputs of one tool that are one file (`--out f --report f`): the message says so, not that f is an input.
TEST_F(OutputFileTest, RefusesAnOutputThatIsAnotherOutput) {
  kt_common::OutputTarget target{path("f"), true, {path("samples.csv")}, false, {path("f")}};
  const std::string problem = refusal(target);
  EXPECT_EQ("cannot write " + path("f") + ": the outputs " + path("f") + " and " + path("f") +
                " are the same file; give each output its own file",
            problem);
  std::ofstream(path("report.md")) << "old";
  ASSERT_EQ(0, link(path("report.md").c_str(), path("hard.md").c_str()));
  target = {path("hard.md"), true, {}, false, {path("report.md")}};
  EXPECT_NE(std::string::npos, refusal(target).find("are the same file")) << refusal(target);
  EXPECT_EQ("old", kt_common::readWholeFile(path("report.md")));
  target.other_outputs = {path("other.md")};
  kt_common::writeOutputBytes(target, "new");
  EXPECT_EQ("new", kt_common::readWholeFile(path("hard.md")));
}

TEST_F(OutputFileTest, MissingFoldersAreRefusedOrCreatedOnRequest) {
  const std::string nested = path("a/b/report.csv");
  EXPECT_NE(std::string::npos, refusal({nested, false, {}, false}).find("does not exist"));
  EXPECT_EQ(std::vector<std::string>{}, entries());
  EXPECT_FALSE(kt_common::outputProblem({nested, false, {}, true}));
  kt_common::writeOutputBytes({nested, false, {}, true}, "x");
  EXPECT_EQ("x", kt_common::readWholeFile(nested));
  std::ofstream(path("plain")) << "";
  EXPECT_NE(std::string::npos, refusal({path("plain/report.csv"), false, {}, true}).find("Not a directory"));
}

TEST_F(OutputFileTest, AFailedProducerLeavesTheOldFileAndNoTemporaryOrFolder) {
  std::ofstream(path("a.txt")) << "old";
  EXPECT_THROW(kt_common::writeOutputFile({path("a.txt"), true, {}, false},
                               [](const std::string& temporary) {
                                 std::ofstream(temporary) << "half";
                                 throw std::runtime_error("producer failed");
                               }),
               std::runtime_error);
  EXPECT_EQ("old", kt_common::readWholeFile(path("a.txt")));
  EXPECT_THROW(kt_common::writeOutputFile({path("new/b.txt"), false, {}, true},
                               [](const std::string&) { throw std::runtime_error("producer failed"); }),
               std::runtime_error);
  EXPECT_EQ(std::vector<std::string>{"a.txt"}, entries());  // no temporary, no folder "new"
}

TEST_F(OutputFileTest, AWriteBeyondTheFileSizeLimitIsAnErrorNotAKill) {
  std::ofstream(path("a.txt")) << "old";
  // In a child: RLIMIT_FSIZE of 4 KiB, SIGXFSZ at its default (kill), 1 MiB to write.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const rlimit limit{4096, 4096};
    setrlimit(RLIMIT_FSIZE, &limit);
    signal(SIGXFSZ, SIG_DFL);
    try {
      kt_common::writeOutputBytes({path("a.txt"), true, {}, false}, std::string(1 << 20, 'x'));
    } catch (const std::runtime_error& e) {
      _exit(std::string(e.what()).find("File too large") != std::string::npos ? 3 : 4);
    }
    _exit(5);
  }
  int status = 0;
  ASSERT_EQ(child, waitpid(child, &status, 0));
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(3, WEXITSTATUS(status));
  EXPECT_EQ("old", kt_common::readWholeFile(path("a.txt")));
  EXPECT_EQ(std::vector<std::string>{"a.txt"}, entries());
  expectGoodWriteStillWorks();
}

TEST_F(OutputFileTest, StreamsAreWrittenWhole) {
  kt_common::writeOutputStream({path("s.csv"), false, {}, false}, [](std::ostream& out) { out << "a,b\n1,2\n"; });
  EXPECT_EQ("a,b\n1,2\n", kt_common::readWholeFile(path("s.csv")));
  EXPECT_TRUE(kt_common::outputProblem({"", false, {}, false}));
}
