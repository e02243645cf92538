#include "monitor/source.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <thread>

#include "lyapcert/error.h"

namespace lyapcert::monitor {
namespace {

constexpr std::size_t kChunk = 1 << 16;
// A followed file is re-checked this often at its end (milliseconds).
constexpr int kFollowPollMs = 20;

std::string Errno() { return std::strerror(errno); }

class FileSource final : public LineSource {
 public:
  FileSource(std::string path, bool follow) : path_(std::move(path)), follow_(follow) {
    if (!Open()) {
      throw InputError(path_, 0, "", "cannot open the file to monitor: " + Errno());
    }
  }
  ~FileSource() override {
    if (fd_ >= 0) ::close(fd_);
  }

  Event Next(std::string* line, int timeout_ms) override {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (true) {
      if (PopLine(line)) return Event::kLine;
      char chunk[kChunk];
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n > 0) {
        Append(chunk, static_cast<std::size_t>(n));
        offset_ += n;
        // Back to the caller after each chunk, line or not: a stop request is
        // seen within a poll whatever the input does.
        return PopLine(line) ? Event::kLine : Event::kIdle;
      }
      if (n < 0 && errno == EINTR) return Event::kIdle;
      if (n < 0) throw InputError(path_, 0, "", "cannot read: " + Errno());
      // End of the file for now.
      if (!follow_) return PopPartial(line) ? Event::kLine : Event::kEnd;
      if (Rotated()) return Event::kRestart;
      if (std::chrono::steady_clock::now() >= deadline) return Event::kIdle;
      std::this_thread::sleep_for(std::chrono::milliseconds(kFollowPollMs));
    }
  }

  bool Backlog() const override { return HasCompleteLine(); }

 private:
  bool Open() {
    fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) return false;
    struct stat st {};
    if (::fstat(fd_, &st) == 0) {
      device_ = st.st_dev;
      inode_ = st.st_ino;
    }
    offset_ = 0;
    return true;
  }

  // At the end of the file: was it truncated in place or replaced by a new
  // file under the same name? Either way the stream restarts from the top.
  bool Rotated() {
    struct stat own {};
    if (::fstat(fd_, &own) == 0 && own.st_size < offset_) {
      ::lseek(fd_, 0, SEEK_SET);
      offset_ = 0;
      DiscardBuffer();
      Notice(path_ + ": file truncated, reading it again from the start");
      return true;
    }
    struct stat named {};
    if (::stat(path_.c_str(), &named) != 0) return false;  // mid-rotation: keep the old one
    if (named.st_dev == device_ && named.st_ino == inode_) return false;
    const int old_fd = fd_;
    if (!Open()) {
      fd_ = old_fd;
      return false;
    }
    ::close(old_fd);
    DiscardBuffer();
    Notice(path_ + ": file replaced (rotation), reading the new one from the start");
    return true;
  }

  std::string path_;
  bool follow_;
  int fd_ = -1;
  dev_t device_ = 0;
  ino_t inode_ = 0;
  off_t offset_ = 0;
};

class DescriptorSource final : public LineSource {
 public:
  explicit DescriptorSource(int fd) : fd_(fd) {}

  Event Next(std::string* line, int timeout_ms) override {
    while (true) {
      if (PopLine(line)) return Event::kLine;
      if (ended_) return Event::kEnd;
      pollfd p{fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, timeout_ms);
      if (ready == 0 || (ready < 0 && errno == EINTR)) return Event::kIdle;
      if (ready < 0) throw InputError("<stdin>", 0, "", "cannot poll: " + Errno());
      char chunk[kChunk];
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n > 0) {
        Append(chunk, static_cast<std::size_t>(n));
        return PopLine(line) ? Event::kLine : Event::kIdle;
      }
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) return Event::kIdle;
      ended_ = true;
      if (PopPartial(line)) return Event::kLine;
    }
  }

  bool Backlog() const override { return HasCompleteLine(); }

 private:
  int fd_;
  bool ended_ = false;
};

class TcpSource final : public LineSource {
 public:
  TcpSource(const std::string& address, int* bound_port) {
    std::string host;
    int port = 0;
    ParseAddress(address, "listen", &host, &port);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
      throw InputError("", 0, "listen", "'" + address + "' is not an IPv4 address and port");
    }
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) throw InputError("", 0, "listen", "cannot open a socket: " + Errno());
    const int yes = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_fd_, 4) != 0) {
      const std::string why = Errno();
      ::close(listen_fd_);
      throw InputError("", 0, "listen", "cannot listen on '" + address + "': " + why);
    }
    socklen_t length = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &length);
    if (bound_port != nullptr) *bound_port = ntohs(addr.sin_port);
  }
  ~TcpSource() override {
    if (client_fd_ >= 0) ::close(client_fd_);
    ::close(listen_fd_);
  }

  Event Next(std::string* line, int timeout_ms) override {
    while (true) {
      if (PopLine(line)) return Event::kLine;
      pollfd p[2] = {{listen_fd_, POLLIN, 0}, {client_fd_, POLLIN, 0}};
      const int ready = ::poll(p, client_fd_ >= 0 ? 2 : 1, timeout_ms);
      if (ready == 0 || (ready < 0 && errno == EINTR)) return Event::kIdle;
      if (ready < 0) throw InputError("", 0, "listen", "cannot poll: " + Errno());
      if (client_fd_ >= 0 && (p[1].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
        char chunk[kChunk];
        const ssize_t n = ::read(client_fd_, chunk, sizeof chunk);
        if (n > 0) {
          Append(chunk, static_cast<std::size_t>(n));
          return PopLine(line) ? Event::kLine : Event::kIdle;
        }
        if (n < 0 && errno == EINTR) return Event::kIdle;
        ::close(client_fd_);
        client_fd_ = -1;
        // A row the disconnect cut off ("3.00,0,0.") is not data.
        std::string cut;
        if (PopPartial(&cut)) {
          Notice("client disconnected in the middle of a row (" + std::to_string(cut.size()) +
                 " bytes, dropped); waiting for the next one");
        } else {
          Notice("client disconnected; waiting for the next one");
        }
        continue;
      }
      if ((p[0].revents & POLLIN) != 0) {
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (fd < 0) continue;
        if (client_fd_ >= 0) {
          ::close(client_fd_);
          Notice("new client connected; the previous one is closed");
        } else {
          Notice("client connected");
        }
        client_fd_ = fd;
        DiscardBuffer();
        return Event::kRestart;
      }
    }
  }

  bool Backlog() const override { return HasCompleteLine(); }

 private:
  int listen_fd_ = -1;
  int client_fd_ = -1;
};

}  // namespace

std::string LineSource::TakeNotice() {
  std::string out;
  out.swap(notice_);
  return out;
}

void LineSource::Notice(const std::string& text) {
  if (!notice_.empty()) notice_ += '\n';
  notice_ += text;
}

bool LineSource::HasCompleteLine() const {
  return buffer_.find('\n', std::max(offset_, scanned_)) != std::string::npos;
}

void LineSource::Append(const char* data, std::size_t size) {
  if (skipping_) {
    const void* newline = std::memchr(data, '\n', size);
    if (newline == nullptr) return;
    const std::size_t rest = static_cast<const char*>(newline) - data + 1;
    skipping_ = false;
    data += rest;
    size -= rest;
  }
  buffer_.append(data, size);
  if (buffer_.size() - offset_ <= kMaxLineBytes || HasCompleteLine()) return;
  // An unterminated line beyond the limit: drop it up to its newline.
  buffer_.erase(offset_);
  scanned_ = offset_;
  skipping_ = true;
  ++skipped_lines_;
  Notice("skipped a line longer than " + std::to_string(kMaxLineBytes >> 20) + " MiB (" +
         std::to_string(skipped_lines_) + " so far)");
}

bool LineSource::PopLine(std::string* line) {
  const std::size_t end = buffer_.find('\n', std::max(offset_, scanned_));
  if (end == std::string::npos) {
    // Keep only the unterminated tail so the buffer does not grow.
    if (offset_ > 0) {
      buffer_.erase(0, offset_);
      offset_ = 0;
    }
    scanned_ = buffer_.size();
    return false;
  }
  line->assign(buffer_, offset_, end - offset_);
  offset_ = end + 1;
  scanned_ = offset_;
  return true;
}

bool LineSource::PopPartial(std::string* line) {
  if (offset_ >= buffer_.size()) {
    DiscardBuffer();
    return false;
  }
  line->assign(buffer_, offset_, std::string::npos);
  DiscardBuffer();
  return true;
}

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

void ParseAddress(const std::string& address, const std::string& what, std::string* host,
                  int* port) {
  const std::size_t colon = address.rfind(':');
  *host = colon == std::string::npos ? "127.0.0.1" : address.substr(0, colon);
  if (host->empty() || *host == "localhost") *host = "127.0.0.1";
  const std::string digits = colon == std::string::npos ? address : address.substr(colon + 1);
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, *port);
  if (digits.empty() || ec != std::errc() || ptr != end || *port < 0 || *port > 65535) {
    throw InputError("", 0, what, "'" + address + "' is not HOST:PORT with a port in 0..65535");
  }
}

std::unique_ptr<LineSource> OpenFileSource(const std::string& path, bool follow) {
  return std::make_unique<FileSource>(path, follow);
}

std::unique_ptr<LineSource> OpenDescriptorSource(int fd) {
  return std::make_unique<DescriptorSource>(fd);
}

std::unique_ptr<LineSource> OpenTcpSource(const std::string& address, int* bound_port) {
  return std::make_unique<TcpSource>(address, bound_port);
}

}  // namespace lyapcert::monitor
