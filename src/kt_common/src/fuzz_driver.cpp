#include "kt_common/testing/fuzz_driver.hpp"

#include <fcntl.h>
#include <sanitizer/common_interface_defs.h>
#include <signal.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>
#include <typeinfo>

// The sanitizer allocator's hooks (libsanitizer's allocator_interface.h, which GCC does not install): called for
// every malloc/new and free of the process.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace kt_common {
namespace fuzz {

namespace {

// The scratch files handed out, removed when fuzzMain returns.
std::set<std::string>& scratchFiles() {
  static std::set<std::string> files;
  return files;
}

}  // namespace

std::string scratchPath(const std::string& name) {
  std::string path =
      (std::filesystem::temp_directory_path() / ("kt_fuzz_" + std::to_string(::getpid()) + "_" + name)).string();
  scratchFiles().insert(path);
  return path;
}

void writeScratchFile(const std::string& path, const std::string& input) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(input.data(), static_cast<std::streamsize>(input.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path);
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return lines;
    start = end + 1;
  }
}

namespace {

// The input being run, for the reports written from signal handlers and the sanitizers' death callback: those may
// only use async-signal-safe calls, so everything they need is prepared here before the input runs.
struct Current {
  const char* data = nullptr;  // null between inputs
  std::size_t size = 0;
  char finding_path[4096] = {};  // where the input is written on a finding
  const char* target = "";
  bool armed = false;             // counting allocations of the target (not of the driver)
  std::size_t allocated = 0;      // bytes allocated by the current input so far
  std::size_t max_allocated = 0;  // the largest per-input total of the run, for the summary
  std::size_t alloc_limit = 0;
  bool reported = false;
} g_current;

void writeAll(int fd, const char* text, std::size_t n) {
  while (n > 0) {
    const ssize_t done = ::write(fd, text, n);
    if (done <= 0) return;
    text += done;
    n -= static_cast<std::size_t>(done);
  }
}

void writeText(const char* text) { writeAll(STDERR_FILENO, text, std::strlen(text)); }

void writeNumber(std::size_t value) {
  char digits[24];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  char out[24];
  for (int i = 0; i < n; ++i) out[i] = digits[n - 1 - i];
  writeAll(STDERR_FILENO, out, static_cast<std::size_t>(n));
}

// Writes the current input to its finding file and prints the path and the bytes (C escapes, at most 1 KiB).
// Async-signal-safe. Outside an input (e.g. LeakSanitizer's report at exit) there is no input to name.
void reportInput(const char* reason) {
  if (g_current.data == nullptr || g_current.reported) return;
  g_current.reported = true;
  g_current.armed = false;
  writeText("\n==== fuzz ");
  writeText(g_current.target);
  writeText(": FINDING: ");
  writeText(reason);
  writeText("\n==== input (");
  writeNumber(g_current.size);
  writeText(" bytes) written to ");
  writeText(g_current.finding_path);
  writeText("\n==== bytes: \"");
  const int fd = ::open(g_current.finding_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    writeAll(fd, g_current.data, g_current.size);
    ::close(fd);
  }
  static const char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < g_current.size && i < 1024; ++i) {
    const auto c = static_cast<unsigned char>(g_current.data[i]);
    char escaped[4] = {'\\', 'x', kHex[c >> 4], kHex[c & 15]};
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '"') {
      writeAll(STDERR_FILENO, reinterpret_cast<const char*>(&c), 1);
    } else {
      writeAll(STDERR_FILENO, escaped, 4);
    }
  }
  writeText(g_current.size > 1024 ? "\"...\n" : "\"\n");
}

void onSanitizerDeath() { reportInput("sanitizer report (above)"); }

// UBSan (a library of its own in GCC, with its own death callback) reports through abort() with
// UBSAN_OPTIONS=abort_on_error=1; so do failed assertions and std::terminate.
void onAbort(int) {
  reportInput("abort() (a UBSan report, an assertion or std::terminate above)");
  ::_exit(1);
}

void onTimeout(int) {
  reportInput("timeout (--timeout-ms exceeded)");
  ::_exit(1);
}

void onMalloc(const volatile void*, std::size_t size) {
  if (!g_current.armed) return;
  g_current.allocated += size;
  if (g_current.allocated > g_current.alloc_limit) {
    reportInput("the input allocated more than --max-alloc-mb (allocation stack below)");
    __sanitizer_print_stack_trace();
    ::_exit(1);
  }
}

void onFree(const volatile void*) {}

// splitmix64: a fixed, portable sequence for a seed (the standard distributions are implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) for n > 0 (the modulo bias is irrelevant here).
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t state_;
};

// Values at the edges of the formats' fields: sizes, counts, signed/unsigned limits, 1e6.
constexpr std::uint32_t kInterestingIntegers[] = {
    0,          1,          2,          3,          4,          7,          8,         16,         64,
    255,        256,        1024,       4096,       65535,      65536,      1000000,   0x10000000, 0x3fffffff,
    0x40000000, 0x7ffffffe, 0x7fffffff, 0x80000000, 0x80000001, 0xfffffffe, 0xffffffff};
constexpr std::uint32_t kInterestingFloatBits[] = {
    0x7fc00000,  // NaN
    0x7f800000,  // +inf
    0xff800000,  // -inf
    0x7f7fffff,  // largest float
    0x00000001,  // smallest subnormal
    0x80000000,  // -0
    0x00000000,  // 0
    0xbf800000,  // -1
};
constexpr char kInterestingBytes[] = {'\0', '\x01', '\x7f', '\x80', '\xff', ' ', '\t', '\r', '\n', '#',
                                      ',',  '-',    '+',    '.',    'e',    'E', '0',  '9',  'n',  'i'};

class Mutator {
 public:
  Mutator(std::uint64_t seed, const std::vector<std::string>& seeds, const std::vector<std::string>& dictionary,
          std::size_t max_size)
      : rng_(seed), seeds_(seeds), dictionary_(dictionary), max_size_(max_size) {}

  // A seed with 1, 2, 4 or 8 stacked mutations.
  std::string next() {
    std::string s = seeds_[rng_.below(seeds_.size())];
    const int count = 1 << rng_.below(4);
    for (int i = 0; i < count; ++i) mutate(s);
    if (s.size() > max_size_) s.resize(max_size_);
    return s;
  }

 private:
  void writeLittleEndian(std::string& s, std::uint32_t value, std::size_t width) {
    if (s.size() < width) return;
    // Half of the writes at a 4-byte field offset (the weights file's header and sizes), the others anywhere.
    std::size_t at = rng_.below(s.size() - width + 1);
    if (rng_.below(2) == 0) at -= at % 4;
    for (std::size_t b = 0; b < width; ++b) s[at + b] = static_cast<char>((value >> (8 * b)) & 0xff);
  }

  void mutate(std::string& s) {
    enum Op {
      kFlipBit,
      kRandomByte,
      kInterestingByte,
      kInsertBytes,
      kDeleteRange,
      kDuplicateRange,
      kTruncate,
      kSplice,
      kInteger,
      kFloat,
      kInsertToken,
      kOverwriteToken,
      kOpCount
    };
    Op op = static_cast<Op>(rng_.below(kOpCount));
    if (s.empty() && op != kSplice && op != kInsertToken) op = kInsertBytes;
    if ((op == kInsertToken || op == kOverwriteToken) && dictionary_.empty()) op = kInterestingByte;
    switch (op) {
      case kFlipBit: s[rng_.below(s.size())] ^= static_cast<char>(1 << rng_.below(8)); break;
      case kRandomByte: s[rng_.below(s.size())] = static_cast<char>(rng_.below(256)); break;
      case kInterestingByte: s[rng_.below(s.size())] = kInterestingBytes[rng_.below(sizeof(kInterestingBytes))]; break;
      case kInsertBytes: {
        std::string bytes(1 + rng_.below(8), '\0');
        for (char& c : bytes) c = static_cast<char>(rng_.below(256));
        s.insert(rng_.below(s.size() + 1), bytes);
        break;
      }
      case kDeleteRange: {
        const std::size_t at = rng_.below(s.size());
        const std::size_t longest = rng_.below(4) == 0 ? s.size() - at : std::min<std::size_t>(16, s.size() - at);
        s.erase(at, 1 + rng_.below(longest));
        break;
      }
      case kDuplicateRange: {
        const std::size_t from = rng_.below(s.size());
        const std::string chunk = s.substr(from, 1 + rng_.below(std::min<std::size_t>(64, s.size() - from)));
        s.insert(rng_.below(s.size() + 1), chunk);
        break;
      }
      case kTruncate: s.resize(rng_.below(s.size() + 1)); break;
      case kSplice: {
        const std::string& other = seeds_[rng_.below(seeds_.size())];
        s = s.substr(0, rng_.below(s.size() + 1)) + other.substr(rng_.below(other.size() + 1));
        break;
      }
      case kInteger: {
        const std::size_t widths[] = {1, 2, 4};
        writeLittleEndian(s, kInterestingIntegers[rng_.below(std::size(kInterestingIntegers))], widths[rng_.below(3)]);
        break;
      }
      case kFloat: writeLittleEndian(s, kInterestingFloatBits[rng_.below(std::size(kInterestingFloatBits))], 4); break;
      case kInsertToken: s.insert(rng_.below(s.size() + 1), dictionary_[rng_.below(dictionary_.size())]); break;
      case kOverwriteToken: {
        const std::string& token = dictionary_[rng_.below(dictionary_.size())];
        const std::size_t at = rng_.below(s.size());
        s.replace(at, std::min(token.size(), s.size() - at), token);
        break;
      }
      case kOpCount: break;
    }
  }

  Rng rng_;
  const std::vector<std::string>& seeds_;
  const std::vector<std::string>& dictionary_;
  std::size_t max_size_;
};

struct Options {
  std::string corpus;
  long long iterations = -1;
  std::uint64_t seed = 1;
  long timeout_ms = 2000;
  std::size_t max_alloc_mb = 64;
  std::string findings = "fuzz_findings";
};

std::optional<Options> parseOptions(int argc, char** argv, std::string& error) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      error = "missing value after " + flag;
      return std::nullopt;
    }
    const std::string value = argv[++i];
    try {
      if (flag == "--corpus") {
        o.corpus = value;
      } else if (flag == "--iterations") {
        o.iterations = std::stoll(value);
      } else if (flag == "--seed") {
        o.seed = std::stoull(value);
      } else if (flag == "--timeout-ms") {
        o.timeout_ms = std::stol(value);
      } else if (flag == "--max-alloc-mb") {
        o.max_alloc_mb = std::stoul(value);
      } else if (flag == "--findings") {
        o.findings = value;
      } else {
        error = "unknown option " + flag;
        return std::nullopt;
      }
    } catch (const std::logic_error&) {
      error = "bad value '" + value + "' for " + flag;
      return std::nullopt;
    }
  }
  if (o.corpus.empty() || o.iterations < 0 || o.timeout_ms <= 0 || o.max_alloc_mb == 0) {
    error = "--corpus DIR and --iterations N >= 0 are required; --timeout-ms and --max-alloc-mb must be positive";
    return std::nullopt;
  }
  return o;
}

// The corpus files in name order (the run must not depend on the directory's order).
std::vector<std::string> readCorpus(const std::string& dir) {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file()) paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<std::string> seeds;
  for (const auto& path : paths) {
    std::ifstream in(path, std::ios::binary);
    seeds.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return seeds;
}

std::string describe(const std::exception& e) { return std::string(typeid(e).name()) + ": " + e.what(); }

int runTarget(int argc, char** argv, const Target& target) {
  std::string error;
  const std::optional<Options> options = parseOptions(argc, argv, error);
  if (!options) {
    std::cerr << "fuzz_" << target.name << ": " << error << "\n"
              << "usage: fuzz_" << target.name
              << " --corpus DIR --iterations N [--seed S] [--timeout-ms T] [--max-alloc-mb M] [--findings DIR]\n";
    return 1;
  }
  const std::vector<std::string> seeds = readCorpus(options->corpus);
  if (seeds.empty()) {
    std::cerr << "fuzz_" << target.name << ": no seed files in " << options->corpus << "\n";
    return 1;
  }
  std::filesystem::create_directories(options->findings);

  g_current.target = target.name.c_str();
  g_current.alloc_limit = options->max_alloc_mb << 20;
  __sanitizer_set_death_callback(onSanitizerDeath);
  __sanitizer_install_malloc_and_free_hooks(onMalloc, onFree);
  struct sigaction alarm_action {};
  alarm_action.sa_handler = onTimeout;
  sigaction(SIGALRM, &alarm_action, nullptr);
  struct sigaction abort_action {};
  abort_action.sa_handler = onAbort;
  sigaction(SIGABRT, &abort_action, nullptr);
  itimerval timer{};
  timer.it_value.tv_sec = options->timeout_ms / 1000;
  timer.it_value.tv_usec = (options->timeout_ms % 1000) * 1000;
  const itimerval disarm{};

  // Inputs grow by inserts and splices; beyond 16 times the largest seed they only cost time.
  std::size_t largest = 64;
  for (const auto& s : seeds) largest = std::max(largest, s.size());
  Mutator mutator(options->seed, seeds, target.dictionary, 16 * largest);

  const auto start = std::chrono::steady_clock::now();
  const long long total = static_cast<long long>(seeds.size()) + options->iterations;
  long long accepted = 0;
  for (long long index = 0; index < total; ++index) {
    const std::string input = index < static_cast<long long>(seeds.size()) ? seeds[index] : mutator.next();
    std::snprintf(g_current.finding_path, sizeof(g_current.finding_path), "%s/%s-seed%llu-input%lld",
                  options->findings.c_str(), target.name.c_str(), static_cast<unsigned long long>(options->seed),
                  index);
    g_current.data = input.data();
    g_current.size = input.size();
    std::string escaped;  // what escaped the target, if anything
    setitimer(ITIMER_REAL, &timer, nullptr);
    g_current.allocated = 0;
    g_current.armed = true;
    try {
      if (target.run(input)) ++accepted;
    } catch (const Finding& e) {
      escaped = std::string("property violated: ") + e.what();
    } catch (const std::exception& e) {
      escaped = "exception escaped the parser: " + describe(e);
    } catch (...) {
      escaped = "a non-std exception escaped the parser";
    }
    g_current.armed = false;
    setitimer(ITIMER_REAL, &disarm, nullptr);
    g_current.max_allocated = std::max(g_current.max_allocated, g_current.allocated);
    if (!escaped.empty()) reportInput(escaped.c_str());
    g_current.data = nullptr;
    if (!escaped.empty()) return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream summary;
  summary.precision(3);
  summary << "fuzz_" << target.name << ": " << seeds.size() << " seeds + " << options->iterations << " mutations (seed "
          << options->seed << "), " << accepted << " accepted, 0 findings, at most "
          << (g_current.max_allocated + 1023) / 1024 << " KiB allocated per input, " << seconds << " s\n";
  std::cout << summary.str();
  return 0;
}

}  // namespace

int fuzzMain(int argc, char** argv, const Target& target) {
  const int status = runTarget(argc, argv, target);
  for (const std::string& path : scratchFiles()) std::filesystem::remove(path);
  return status;
}

}  // namespace fuzz
}  // namespace kt_common
