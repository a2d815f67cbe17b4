#include "claim.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "dst/sweep/files.hpp"

namespace dst::sweep {

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

std::string BootId() {
  auto text = ReadFileText("/proc/sys/kernel/random/boot_id");
  if (!text) return "";
  std::istringstream in(*text);
  std::string id;
  in >> id;
  return id;
}

long long ProcessStartTicks(long pid) {
  if (pid <= 0) return kUnknownStart;
  auto text = ReadFileText(fmt::format("/proc/{}/stat", pid));
  if (!text) return kUnknownStart;
  // "pid (comm) state ppid ...": comm may hold spaces and parentheses, so count
  // the fields after its last ')'; the start time is field 22, the 20th after it.
  const std::size_t close = text->rfind(')');
  if (close == std::string::npos) return kUnknownStart;
  std::istringstream in(text->substr(close + 1));
  std::string field;
  for (int k = 3; k < 22; ++k) in >> field;
  long long start = kUnknownStart;
  if (!(in >> start)) return kUnknownStart;
  return start;
}

namespace {

// An empty or unparseable claim younger than this may be one being written this
// instant (open, then write); older, it is what a failed write or a crash between
// open and write left, and nobody holds it.
constexpr double kUnreadableClaimGraceSeconds = 5.0;

// A process named by a claim: the pid and, to tell it from a later process that
// reused the pid, its start time (/proc/PID/stat field 22).
struct ClaimedProcess {
  long pid = 0;
  long long start = kUnknownStart;  // claims of older builds carry none
};

// The text of a claim file:
//   PID HOST BOOT_ID START      (the dst make that claimed the run)
//   worker PID START            (its engine, once started)
// Older builds wrote "PID HOST" and "worker PID": read as unknown boot and starts.
struct ClaimHolder {
  ClaimedProcess owner;
  std::string host;
  std::string boot_id;  // empty: unknown
  ClaimedProcess worker;
};

enum class ClaimRead { kMissing, kUnreadable, kOk };

std::string Field(const std::string& s) { return s.empty() ? "-" : s; }

bool ParseStart(const std::string& word, long long* start) {
  if (word == "-") return true;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(word.c_str(), &end, 10);
  if (errno != 0 || end == word.c_str() || *end != '\0' || v < 0) return false;
  *start = v;
  return true;
}

ClaimRead ParseHolder(const std::string& text, ClaimHolder* holder) {
  std::istringstream lines(text);
  std::string line;
  if (!std::getline(lines, line)) return ClaimRead::kUnreadable;
  std::istringstream first(line);
  std::string pid, host, boot, start, extra;
  if (!(first >> pid >> host)) return ClaimRead::kUnreadable;
  char* end = nullptr;
  holder->owner.pid = std::strtol(pid.c_str(), &end, 10);
  if (end == pid.c_str() || *end != '\0' || holder->owner.pid <= 0) return ClaimRead::kUnreadable;
  holder->host = host;
  if (first >> boot) {
    if (!(first >> start) || (first >> extra)) return ClaimRead::kUnreadable;
    holder->boot_id = boot == "-" ? "" : boot;
    if (!ParseStart(start, &holder->owner.start)) return ClaimRead::kUnreadable;
  }
  if (std::getline(lines, line)) {
    std::istringstream worker(line);
    std::string word, wpid, wstart;
    // A worker line cut short by a full disk names no process: ignore it.
    if (worker >> word >> wpid && word == "worker") {
      holder->worker.pid = std::strtol(wpid.c_str(), &end, 10);
      if (end == wpid.c_str() || *end != '\0') holder->worker.pid = 0;
      if (worker >> wstart && !ParseStart(wstart, &holder->worker.start)) holder->worker.start = kUnknownStart;
    }
  }
  return ClaimRead::kOk;
}

ClaimRead ReadHolder(const std::string& path, ClaimHolder* holder, std::string* raw = nullptr) {
  auto text = ReadFileText(path);
  if (!text) return ClaimRead::kMissing;
  if (raw) *raw = *text;
  return ParseHolder(*text, holder);
}

double AgeSeconds(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return 0.0;
  return std::difftime(std::time(nullptr), st.st_mtime);
}

bool ProcessExists(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

// An exited process not yet reaped (state Z): kill(pid, 0) still succeeds, and in
// a container whose init never reaps orphans it stays so. It runs no more.
bool IsZombie(long pid) {
  const auto text = ReadFileText(fmt::format("/proc/{}/stat", pid));
  if (!text) return false;
  const std::size_t close = text->rfind(')');
  return close != std::string::npos && text->compare(close, 3, ") Z") == 0;
}

// Whether the claimed process still runs, with why it is believed so (or not).
ClaimLiveness ProcessLiveness(const ClaimedProcess& p, const char* what) {
  if (!ProcessExists(p.pid)) return {false, fmt::format("{} pid {} is gone", what, p.pid)};
  if (IsZombie(p.pid)) return {false, fmt::format("{} pid {} has exited (a zombie, not yet reaped)", what, p.pid)};
  if (p.start == kUnknownStart)
    return {true, fmt::format("{} pid {} exists (the claim records no start time to check it against)", what, p.pid)};
  const long long now = ProcessStartTicks(p.pid);
  if (now == kUnknownStart)
    return {true, fmt::format("{} pid {} exists (its start time cannot be read)", what, p.pid)};
  if (now != p.start)
    return {false, fmt::format("{} pid {} now belongs to another process (started at tick {}, the claim's at {})",
                               what, p.pid, now, p.start)};
  return {true, fmt::format("{} pid {} runs, started at tick {} as the claim records", what, p.pid, p.start)};
}

ClaimLiveness Judge(const ClaimHolder& h) {
  if (h.host != HostName())
    return {true, fmt::format("held on another host, {}, where it cannot be checked from here; remove the claim "
                              "if no dst make runs there",
                              h.host)};
  const std::string boot = BootId();
  if (!h.boot_id.empty() && !boot.empty() && h.boot_id != boot)
    return {false, fmt::format("this host rebooted since the claim (boot id {}, now {})", h.boot_id, boot)};
  const ClaimLiveness owner = ProcessLiveness(h.owner, "dst make");
  if (owner.alive) return owner;
  // A killed dst make leaves its engine running: the claim holds until both are gone.
  if (h.worker.pid > 0) {
    const ClaimLiveness worker = ProcessLiveness(h.worker, "its engine");
    if (worker.alive) return {true, owner.why + ", but " + worker.why};
    return {false, owner.why + " and " + worker.why};
  }
  return owner;
}

ClaimLiveness JudgeFile(const std::string& path, ClaimRead read, const ClaimHolder& holder) {
  if (read == ClaimRead::kMissing) return {false, "no claim"};
  if (read == ClaimRead::kUnreadable) {
    const double age = AgeSeconds(path);
    if (age < kUnreadableClaimGraceSeconds)
      return {true, fmt::format("empty or unreadable, {:.0f} s old: being written this instant", age)};
    return {false, fmt::format("empty or unreadable for {:.0f} s (a claim write that failed, or a crash between "
                               "open and write)",
                               age)};
  }
  return Judge(holder);
}

std::string Describe(const ClaimHolder& h) {
  return fmt::format("pid {} on {}", h.owner.pid, h.host);
}

// Creates the claim with O_EXCL: false if it exists. A write that fails (a full
// disk) removes the file, so no empty claim is left behind, and throws.
bool CreateExclusively(const std::string& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return false;
    throw std::runtime_error(fmt::format("cannot create the claim {}: {}", path, std::strerror(errno)));
  }
  const long pid = ::getpid();
  const std::string text =
      fmt::format("{} {} {} {}\n", pid, HostName(), Field(BootId()),
                  ProcessStartTicks(pid) == kUnknownStart ? "-" : std::to_string(ProcessStartTicks(pid)));
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const int write_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    ::unlink(path.c_str());
    throw std::runtime_error(
        fmt::format("cannot write the claim {}: {}", path, std::strerror(written ? errno : write_errno)));
  }
  return true;
}

}  // namespace

bool TryClaim(const std::string& claim_path) {
  std::filesystem::create_directories(std::filesystem::path(claim_path).parent_path());
  if (CreateExclusively(claim_path)) return true;
  ClaimHolder holder;
  std::string seen;
  const ClaimRead read = ReadHolder(claim_path, &holder, &seen);
  // Released between our create and our read: try once more.
  if (read == ClaimRead::kMissing) return CreateExclusively(claim_path);
  const ClaimLiveness liveness = JudgeFile(claim_path, read, holder);
  if (liveness.alive) return false;
  // Stale: take it over by renaming it away first, so two takers cannot both win
  // (only one rename of that name succeeds).
  const std::string stale = claim_path + ".stale." + std::to_string(::getpid());
  if (::rename(claim_path.c_str(), stale.c_str()) != 0) return false;
  const std::string moved = ReadFileText(stale).value_or("");
  if (moved != seen) {
    // Someone else took it over between our read and our rename: put it back.
    ::rename(stale.c_str(), claim_path.c_str());
    return false;
  }
  ::unlink(stale.c_str());
  fmt::print(stderr, "dst: warning: taking over the stale claim {} ({}): {}\n", claim_path,
             read == ClaimRead::kOk ? Describe(holder) : "no holder named", liveness.why);
  return CreateExclusively(claim_path);
}

void RecordClaimWorker(const std::string& claim_path, long worker_pid) {
  int fd = ::open(claim_path.c_str(), O_WRONLY | O_APPEND);
  if (fd < 0) return;
  const long long start = ProcessStartTicks(worker_pid);
  std::string text =
      fmt::format("worker {} {}\n", worker_pid, start == kUnknownStart ? "-" : std::to_string(start));
  [[maybe_unused]] ssize_t written = ::write(fd, text.data(), text.size());
  ::close(fd);
}

void ReleaseClaim(const std::string& claim_path) { ::unlink(claim_path.c_str()); }

ClaimLiveness InspectClaim(const std::string& claim_path) {
  ClaimHolder holder;
  const ClaimRead read = ReadHolder(claim_path, &holder);
  return JudgeFile(claim_path, read, holder);
}

bool ClaimHolderAlive(const std::string& claim_path) { return InspectClaim(claim_path).alive; }

std::string ReadClaimHolder(const std::string& claim_path) {
  ClaimHolder holder;
  const ClaimRead read = ReadHolder(claim_path, &holder);
  if (read == ClaimRead::kMissing) return "nobody";
  const ClaimLiveness liveness = JudgeFile(claim_path, read, holder);
  const std::string who = read == ClaimRead::kOk ? Describe(holder) : "an unnamed holder";
  return fmt::format("{} ({}: {})", who, liveness.alive ? "believed alive" : "stale", liveness.why);
}

}  // namespace dst::sweep
