#include "io/mission_upload.h"

#include <cmath>
#include <cstring>
#include <set>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include "io/error.h"
#include "io/mavlink.h"
#include "io/stopwatch.h"

namespace flue::io {

namespace {

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

std::vector<std::uint8_t> ReadReady(int fd, std::chrono::milliseconds timeout, bool datagram) {
  pollfd p{fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (ready <= 0) return {};
  std::vector<std::uint8_t> buffer(65536);
  const ssize_t n = datagram ? ::recv(fd, buffer.data(), buffer.size(), 0)
                             : ::read(fd, buffer.data(), buffer.size());
  if (n <= 0) return {};
  buffer.resize(static_cast<std::size_t>(n));
  return buffer;
}

class UdpLink : public MavlinkLink {
 public:
  UdpLink(const std::string& host, const std::string& port)
      : socket_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    if (socket_.get() < 0)
      throw IoError("cannot open a UDP socket: " + std::string(std::strerror(errno)));
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || !found) {
      throw InputError("udp:" + host + ":" + port + ": cannot resolve the host");
    }
    const int rc = ::connect(socket_.get(), found->ai_addr, found->ai_addrlen);
    ::freeaddrinfo(found);
    if (rc != 0) throw IoError("udp:" + host + ":" + port + ": " + std::strerror(errno));
  }
  void Send(const std::vector<std::uint8_t>& bytes) override {
    // A refused datagram (nobody listening yet) is a lost packet, as on a radio link.
    (void)::send(socket_.get(), bytes.data(), bytes.size(), 0);
  }
  std::vector<std::uint8_t> Receive(std::chrono::milliseconds timeout) override {
    return ReadReady(socket_.get(), timeout, true);
  }

 private:
  FileDescriptor socket_;
};

speed_t Baud(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
  }
  throw InputError("serial baud rate " + std::to_string(baud) +
                   " is not supported (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)");
}

class SerialLink : public MavlinkLink {
 public:
  SerialLink(const std::string& device, int baud) : fd_(::open(device.c_str(), O_RDWR | O_NOCTTY)) {
    if (fd_.get() < 0) throw IoError(device + ": cannot open: " + std::strerror(errno));
    termios tty{};
    if (::tcgetattr(fd_.get(), &tty) != 0)
      throw IoError(device + ": not a serial port: " + std::strerror(errno));
    ::cfmakeraw(&tty);
    ::cfsetispeed(&tty, Baud(baud));
    ::cfsetospeed(&tty, Baud(baud));
    if (::tcsetattr(fd_.get(), TCSANOW, &tty) != 0)
      throw IoError(device + ": cannot configure: " + std::strerror(errno));
  }
  void Send(const std::vector<std::uint8_t>& bytes) override {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_.get(), bytes.data() + done, bytes.size() - done);
      if (n <= 0) throw IoError("serial write failed: " + std::string(std::strerror(errno)));
      done += static_cast<std::size_t>(n);
    }
  }
  std::vector<std::uint8_t> Receive(std::chrono::milliseconds timeout) override {
    return ReadReady(fd_.get(), timeout, false);
  }

 private:
  FileDescriptor fd_;
};

}  // namespace

std::unique_ptr<MavlinkLink> OpenMavlinkLink(const std::string& address) {
  const auto first = address.find(':');
  const auto last = address.rfind(':');
  const std::string scheme = address.substr(0, first);
  if (first == std::string::npos || first == last) {
    throw InputError("link '" + address + "': expected udp:HOST:PORT or serial:DEVICE:BAUD");
  }
  const std::string middle = address.substr(first + 1, last - first - 1),
                    tail = address.substr(last + 1);
  if (scheme == "udp") return std::make_unique<UdpLink>(middle, tail);
  if (scheme == "serial") {
    char* end = nullptr;
    const long baud = std::strtol(tail.c_str(), &end, 10);
    if (!end || *end != '\0' || baud <= 0)
      throw InputError("link '" + address + "': baud rate is not a number");
    return std::make_unique<SerialLink>(middle, static_cast<int>(baud));
  }
  throw InputError("link '" + address + "': scheme must be udp or serial");
}

std::string UploadOptions::Check() const {
  if (timeout.count() < 10 || timeout.count() > 60000) return "timeout must be 10 ms to 60 s";
  if (retries < 0 || retries > 100) return "retries must be 0 to 100";
  return {};
}

namespace {

class Uploader {
 public:
  Uploader(const Mission& mission, MavlinkLink& link, const UploadOptions& o)
      : mission_(mission), link_(link), o_(o) {}

  UploadSummary Run() {
    const auto start = std::chrono::steady_clock::now();
    if (mission_.items.size() > 65535) throw InputError("a mission holds at most 65535 items");
    summary_.items = mission_.items.size();
    last_sent_ = Message(
        mavlink::kMissionCount,
        mavlink::Pack(mavlink::MissionCount{static_cast<std::uint16_t>(mission_.items.size()),
                                            o_.target_system, o_.target_component, 0}));
    Send(last_sent_);
    std::string waiting_for = "a MISSION_REQUEST for item 0 after MISSION_COUNT";
    int tries = 0;
    while (true) {
      const auto frame = Await();
      if (!frame) {
        if (tries++ >= o_.retries) {
          throw IoError("upload failed: no answer from system " + std::to_string(o_.target_system) +
                        " (waited for " + waiting_for + ", " + std::to_string(o_.retries + 1) +
                        " tries of " + std::to_string(o_.timeout.count()) +
                        " ms); nothing was uploaded");
        }
        Send(last_sent_);
        ++summary_.resent;
        continue;
      }
      if (frame->message_id == mavlink::kMissionRequestInt ||
          frame->message_id == mavlink::kMissionRequest) {
        const mavlink::MissionRequest r = mavlink::UnpackMissionRequest(frame->payload);
        if (r.mission_type != 0) continue;
        if (r.seq >= mission_.items.size()) {
          throw IoError("upload failed: the vehicle asked for item " + std::to_string(r.seq) +
                        " of a " + std::to_string(mission_.items.size()) + "-item mission");
        }
        ++summary_.requests_received;
        if (!requested_.insert(r.seq).second) ++summary_.duplicate_requests;
        last_sent_ = Message(mavlink::kMissionItemInt, mavlink::Pack(Item(r.seq)));
        Send(last_sent_);
        tries = 0;
        waiting_for = "the request after item " + std::to_string(r.seq);
        ReportProgress(o_.progress, {"upload", requested_.size(), mission_.items.size()});
      } else if (frame->message_id == mavlink::kMissionAck) {
        const mavlink::MissionAck ack = mavlink::UnpackMissionAck(frame->payload);
        if (ack.mission_type != 0) continue;
        if (ack.type != mavlink::kMissionAccepted) {
          throw IoError("upload rejected by the vehicle: " + mavlink::MissionResultName(ack.type) +
                        " (after " + std::to_string(requested_.size()) + " of " +
                        std::to_string(mission_.items.size()) +
                        " items); the vehicle's mission is not this one");
        }
        if (requested_.size() != mission_.items.size()) {
          throw IoError("upload failed: the vehicle accepted after asking for " +
                        std::to_string(requested_.size()) + " of " +
                        std::to_string(mission_.items.size()) + " items");
        }
        summary_.seconds = SecondsSince(start);
        return summary_;
      }
    }
  }

 private:
  mavlink::Frame Message(std::uint32_t id, std::vector<std::uint8_t> payload) {
    mavlink::Frame f;
    f.system_id = o_.own_system;
    f.component_id = o_.own_component;
    f.message_id = id;
    f.payload = std::move(payload);
    return f;
  }

  void Send(mavlink::Frame& f) {
    f.sequence = sequence_++;
    link_.Send(mavlink::Encode(f));
    ++summary_.messages_sent;
  }

  mavlink::MissionItemInt Item(std::uint16_t seq) const {
    const MissionItem& m = mission_.items[seq];
    mavlink::MissionItemInt i;
    i.params = m.params;
    const bool global = m.frame == kMavFrameGlobalRelativeAlt;
    i.x = global ? static_cast<std::int32_t>(std::llround(m.latitude_deg * 1e7)) : 0;
    i.y = global ? static_cast<std::int32_t>(std::llround(m.longitude_deg * 1e7)) : 0;
    i.z = global ? m.altitude_m : 0;
    i.seq = seq;
    i.command = m.command;
    i.target_system = o_.target_system;
    i.target_component = o_.target_component;
    i.frame = m.frame;
    i.current = 0;
    i.autocontinue = m.autocontinue ? 1 : 0;
    return i;
  }

  // The next frame from the target addressed to us, within the timeout.
  std::optional<mavlink::Frame> Await() {
    const auto deadline = std::chrono::steady_clock::now() + o_.timeout;
    while (true) {
      if (auto f = parser_.Next()) {
        if (f->system_id != o_.target_system) continue;
        return f;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      const std::vector<std::uint8_t> bytes = link_.Receive(left);
      if (!bytes.empty()) parser_.Feed(bytes.data(), bytes.size());
    }
  }

  const Mission& mission_;
  MavlinkLink& link_;
  const UploadOptions& o_;
  mavlink::Parser parser_;
  mavlink::Frame last_sent_;
  std::uint8_t sequence_ = 0;
  std::set<std::uint16_t> requested_;
  UploadSummary summary_;
};

}  // namespace

UploadSummary UploadMission(const Mission& mission, MavlinkLink& link,
                            const UploadOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  if (mission.items.empty()) throw InputError("the mission has no items");
  return Uploader(mission, link, options).Run();
}

}  // namespace flue::io
