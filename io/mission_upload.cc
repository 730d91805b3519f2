#include "io/mission_upload.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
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

// Waits out the whole timeout unless bytes come: a refused datagram (nobody
// listening yet: ECONNREFUSED from an ICMP reply) or a hung-up port is not an
// answer, so the caller can take an empty result for "the timeout passed".
std::vector<std::uint8_t> ReadReady(int fd, std::chrono::milliseconds timeout, bool datagram) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::vector<std::uint8_t> buffer(65536);
  while (true) {
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
    if (left.count() <= 0) return {};
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    const ssize_t n = datagram ? ::recv(fd, buffer.data(), buffer.size(), 0)
                               : ::read(fd, buffer.data(), buffer.size());
    if (n > 0) {
      buffer.resize(static_cast<std::size_t>(n));
      return buffer;
    }
    if (p.revents & (POLLHUP | POLLERR)) ::usleep(1000);  // do not spin on a closed port
  }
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
  if (deadline.count() < 1000 || deadline.count() > 3600000) return "deadline must be 1 s to 1 h";
  if (max_unproductive < 1 || max_unproductive > 10000)
    return "the limit on messages without progress must be 1 to 10000";
  return {};
}

namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

class Uploader {
 public:
  Uploader(const Mission& mission, MavlinkLink& link, const UploadOptions& o)
      : mission_(mission), link_(link), o_(o) {}

  UploadSummary Run() {
    const SteadyTime start = std::chrono::steady_clock::now();
    deadline_ = start + o_.deadline;
    if (mission_.items.size() > 65535) throw InputError("a mission holds at most 65535 items");
    if (o_.signing) {
      // The spec's replay rule for a stream flue has not heard yet: at most a minute old.
      parser_.SetSigningKey(
          o_.signing->key,
          mavlink::SigningTimestamp(std::chrono::system_clock::now() - std::chrono::minutes(1)));
    }
    summary_.items = mission_.items.size();
    last_sent_ = Message(
        mavlink::kMissionCount,
        mavlink::Pack(mavlink::MissionCount{static_cast<std::uint16_t>(mission_.items.size()),
                                            o_.target_system, o_.target_component, 0}));
    Send(last_sent_);
    waiting_for_ = "a MISSION_REQUEST for item 0 after MISSION_COUNT";
    int tries = 0;
    while (true) {
      const auto frame = Await();
      if (!frame) {
        if (tries++ >= o_.retries) {
          Fail("no answer from system " + std::to_string(o_.target_system) + " (waited for " +
               waiting_for_ + ", " + std::to_string(o_.retries + 1) + " tries of " +
               std::to_string(o_.timeout.count()) + " ms" + Meanwhile() + ")");
        }
        Send(last_sent_);
        ++summary_.resent;
        continue;
      }
      if (frame->message_id == mavlink::kMissionAck) return Acknowledged(*frame, start);
      Answer(mavlink::UnpackMissionRequest(frame->payload));
      tries = 0;
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    const std::string outcome = requested_.empty()
                                    ? "nothing was uploaded"
                                    : "the vehicle's mission is incomplete (it asked for " +
                                          std::to_string(requested_.size()) + " of " +
                                          std::to_string(mission_.items.size()) + " items)";
    throw IoError("upload failed: " + what + "; " + outcome);
  }

  // What came from the vehicle besides the replies, for the failure messages.
  std::string Meanwhile() const {
    std::string text;
    if (heartbeats_ || others_) {
      text += "; meanwhile ";
      text += std::to_string(heartbeats_) + " HEARTBEAT(s) and " + std::to_string(others_) +
              " other message(s)";
    }
    if (summary_.refused) {
      text += "; refused ";
      text += std::to_string(summary_.refused) + " frame(s) from system " +
              std::to_string(o_.target_system) + ":";
      for (const auto& [check, n] : refused_by_check_)
        text += ' ' + std::to_string(n) + ' ' + mavlink::SignatureCheckName(check) + ',';
      text.back() = ';';
      text += " signing is on, so every reply must be signed with the same key";
    }
    return text;
  }

  // Counts a message that brought no progress; too many in a row end the upload.
  void Unproductive(const std::string& what) {
    if (++unproductive_ < o_.max_unproductive) return;
    Fail(std::to_string(unproductive_) + " messages in a row from system " +
         std::to_string(o_.target_system) + " brought no progress (the last: " + what + ")" +
         Meanwhile());
  }

  void Answer(const mavlink::MissionRequest& r) {
    if (r.seq >= mission_.items.size()) {
      throw IoError("upload failed: the vehicle asked for item " + std::to_string(r.seq) +
                    " of a " + std::to_string(mission_.items.size()) + "-item mission");
    }
    ++summary_.requests_received;
    if (requested_.insert(r.seq).second) {
      unproductive_ = 0;
    } else {
      ++summary_.duplicate_requests;
      Unproductive("a request for item " + std::to_string(r.seq) + " again");
    }
    last_sent_ = Message(mavlink::kMissionItemInt, mavlink::Pack(Item(r.seq)));
    Send(last_sent_);
    waiting_for_ = "the request after item " + std::to_string(r.seq);
    ReportProgress(o_.progress, {"upload", requested_.size(), mission_.items.size()});
  }

  UploadSummary Acknowledged(const mavlink::Frame& frame, SteadyTime start) {
    const mavlink::MissionAck ack = mavlink::UnpackMissionAck(frame.payload);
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
    if (o_.signing) {
      // Strictly increasing on flue's stream, or the vehicle takes it for a replay.
      signing_timestamp_ = std::max(mavlink::SigningTimestamp(std::chrono::system_clock::now()),
                                    signing_timestamp_ + 1);
      link_.Send(mavlink::EncodeSigned(f, *o_.signing, signing_timestamp_));
    } else {
      link_.Send(mavlink::Encode(f));
    }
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

  // True for a mission reply from the target (a request or an ACK for the
  // mission, signed when signing is on); anything else from it is counted.
  bool IsReply(const mavlink::Frame& f) {
    if (f.system_id != o_.target_system) return false;  // another system on the link
    if (o_.signing && f.signature != mavlink::SignatureCheck::kValid) {
      ++summary_.refused;
      ++refused_by_check_[f.signature];
      Unproductive("a frame " + mavlink::SignatureCheckName(f.signature));
      return false;
    }
    const bool request =
        f.message_id == mavlink::kMissionRequestInt || f.message_id == mavlink::kMissionRequest;
    const bool reply = (request && mavlink::UnpackMissionRequest(f.payload).mission_type == 0) ||
                       (f.message_id == mavlink::kMissionAck &&
                        mavlink::UnpackMissionAck(f.payload).mission_type == 0);
    if (reply) return true;
    ++summary_.ignored;
    ++(f.message_id == mavlink::kHeartbeat ? heartbeats_ : others_);
    Unproductive(f.message_id == mavlink::kHeartbeat ? "a HEARTBEAT"
                                                     : "message " + std::to_string(f.message_id));
    return false;
  }

  // The next reply within the timeout. Other messages meanwhile do not restart
  // the wait; past the overall deadline the upload fails.
  std::optional<mavlink::Frame> Await() {
    const SteadyTime reply_by = std::min(std::chrono::steady_clock::now() + o_.timeout, deadline_);
    while (true) {
      if (auto f = parser_.Next()) {
        if (IsReply(*f)) return f;
        continue;
      }
      const SteadyTime now = std::chrono::steady_clock::now();
      if (now >= deadline_) {
        Fail("not done within the deadline of " +
             std::to_string(std::chrono::duration_cast<std::chrono::seconds>(o_.deadline).count()) +
             " s (waited for " + waiting_for_ + Meanwhile() + ")");
      }
      if (now >= reply_by) return std::nullopt;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(reply_by - now) +
                        std::chrono::milliseconds(1);
      const std::vector<std::uint8_t> bytes = link_.Receive(left);
      if (bytes.empty()) return std::nullopt;  // the link waited the time out
      parser_.Feed(bytes.data(), bytes.size());
    }
  }

  const Mission& mission_;
  MavlinkLink& link_;
  const UploadOptions& o_;
  SteadyTime deadline_;
  mavlink::Parser parser_;
  mavlink::Frame last_sent_;
  std::string waiting_for_;
  std::uint8_t sequence_ = 0;
  std::uint64_t signing_timestamp_ = 0;
  std::set<std::uint16_t> requested_;
  int unproductive_ = 0;
  std::size_t heartbeats_ = 0, others_ = 0;
  std::map<mavlink::SignatureCheck, std::size_t> refused_by_check_;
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
