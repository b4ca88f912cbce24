#include "atomic_output.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <utility>

#if defined(_WIN32)
#include <process.h>
#define RAYPROBE_GETPID _getpid
#define RAYPROBE_UNLINK _unlink
#else
#include <unistd.h>
#define RAYPROBE_GETPID ::getpid
#define RAYPROBE_UNLINK ::unlink
#endif

#include <rayprobe/probe/error.hpp>

namespace rayprobe::cli {

namespace {

// The temporary file to unlink if a signal ends the program; one output at a time.
char g_pending[4096];
volatile std::sig_atomic_t g_has_pending = 0;

extern "C" void remove_pending_and_reraise(int sig) {
  if (g_has_pending) RAYPROBE_UNLINK(g_pending);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void set_pending(const std::string& path) {
  static bool installed = false;
  if (!installed) {
    std::signal(SIGINT, remove_pending_and_reraise);
    std::signal(SIGTERM, remove_pending_and_reraise);
#ifdef SIGHUP
    std::signal(SIGHUP, remove_pending_and_reraise);
#endif
    installed = true;
  }
  g_has_pending = 0;
  if (path.size() < sizeof g_pending) {
    std::memcpy(g_pending, path.c_str(), path.size() + 1);
    g_has_pending = 1;
  }
}

void clear_pending() { g_has_pending = 0; }

io_error write_error(const std::string& path, const std::string& what) {
  location where;
  where.file = path;
  return io_error("rayprobe.cli", what, where);
}

}  // namespace

atomic_output::atomic_output(std::string path) : path_(std::move(path)) {
  if (path_ == "-") return;
  temp_ = path_ + ".part" + std::to_string(static_cast<long>(RAYPROBE_GETPID()));
  set_pending(temp_);
  file_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!file_) {
    const int e = errno;
    clear_pending();
    RAYPROBE_THROW(write_error(path_, std::string("cannot create output file: ") +
                                          (e != 0 ? std::strerror(e) : "unknown reason")));
  }
}

atomic_output::~atomic_output() {
  if (!committed_) discard();
}

std::ostream& atomic_output::stream() { return path_ == "-" ? std::cout : file_; }

void atomic_output::commit() {
  if (path_ == "-") {
    std::cout.flush();
    if (!std::cout) RAYPROBE_THROW(write_error("<stdout>", "writing failed"));
    committed_ = true;
    return;
  }
  file_.flush();
  file_.close();
  if (!file_) {
    discard();
    RAYPROBE_THROW(write_error(path_, "writing failed (disk full?)"));
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    discard();
    RAYPROBE_THROW(write_error(
        path_, std::string("cannot rename the finished output into place: ") + std::strerror(e)));
  }
  clear_pending();
  committed_ = true;
}

void atomic_output::discard() noexcept {
  if (temp_.empty()) return;
  if (file_.is_open()) file_.close();
  std::remove(temp_.c_str());
  clear_pending();
}

}  // namespace rayprobe::cli
