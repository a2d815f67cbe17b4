#include "dst/sweep/claim.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <sstream>

#include "dst/sweep/files.hpp"

namespace dst::sweep {

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

namespace {

struct ClaimHolder {
  long pid = 0;
  std::string host;
  long worker_pid = 0;  // the engine process, once started: it may outlive its dst make
};

bool ReadHolder(const std::string& path, ClaimHolder* holder) {
  auto text = ReadFileText(path);
  if (!text) return false;
  std::istringstream in(*text);
  in >> holder->pid >> holder->host;
  std::string word;
  if (in >> word && word == "worker") in >> holder->worker_pid;
  return true;
}

bool ProcessExists(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

bool IsAlive(const ClaimHolder& h) {
  if (h.host != HostName()) return true;  // cannot check another machine: respect it
  // A killed dst make leaves its engine running: the claim holds until both are gone.
  return ProcessExists(h.pid) || ProcessExists(h.worker_pid);
}

bool CreateExclusively(const std::string& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) return false;
  std::string text = std::to_string(::getpid()) + " " + HostName() + "\n";
  bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  return ok;
}

}  // namespace

bool TryClaim(const std::string& claim_path) {
  std::filesystem::create_directories(std::filesystem::path(claim_path).parent_path());
  if (CreateExclusively(claim_path)) return true;
  ClaimHolder holder;
  // A claim file still empty is being written this instant: leave it alone.
  if (!ReadHolder(claim_path, &holder) || holder.pid == 0 || IsAlive(holder)) return false;
  // Stale: take it over by renaming it away first, so two takers cannot both win
  // (only one rename of that name succeeds).
  const std::string stale = claim_path + ".stale." + std::to_string(::getpid());
  if (::rename(claim_path.c_str(), stale.c_str()) != 0) return false;
  ClaimHolder moved;
  if (ReadHolder(stale, &moved) && (moved.pid != holder.pid || moved.host != holder.host)) {
    // Someone else took it over between our read and our rename: put it back.
    ::rename(stale.c_str(), claim_path.c_str());
    return false;
  }
  ::unlink(stale.c_str());
  return CreateExclusively(claim_path);
}

void RecordClaimWorker(const std::string& claim_path, long worker_pid) {
  int fd = ::open(claim_path.c_str(), O_WRONLY | O_APPEND);
  if (fd < 0) return;
  std::string text = "worker " + std::to_string(worker_pid) + "\n";
  [[maybe_unused]] ssize_t written = ::write(fd, text.data(), text.size());
  ::close(fd);
}

void ReleaseClaim(const std::string& claim_path) { ::unlink(claim_path.c_str()); }

bool ClaimHolderAlive(const std::string& claim_path) {
  ClaimHolder holder;
  if (!ReadHolder(claim_path, &holder)) return false;
  return holder.pid == 0 || IsAlive(holder);
}

std::string ReadClaimHolder(const std::string& claim_path) {
  ClaimHolder holder;
  if (!ReadHolder(claim_path, &holder)) return "nobody";
  return "pid " + std::to_string(holder.pid) + " on " + holder.host;
}

}  // namespace dst::sweep
