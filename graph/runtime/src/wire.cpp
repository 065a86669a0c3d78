#include "fires/runtime/wire.hpp"

#include <algorithm>
#include <cstring>
#include <random>

#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"

namespace fires::runtime {
namespace {
constexpr char kTokenPrefix[] = "\x01w/";
constexpr std::size_t kTokenPrefixLen = 3;
// Acknowledgement of an end of stream: kAckPrefix + (token without its prefix) + "/" + hex(instance).
// Split literal: a hex escape takes every hex digit after it, so "\x01a/" would be the two bytes
// 0x1a '/' — then no acknowledgement ever matched, and a drain ended only when its subscriber's
// socket closed (in one process: after the whole drain_timeout).
constexpr char kAckPrefix[] =
    "\x01"
    "a/";
static_assert(sizeof kTokenPrefix == kTokenPrefixLen + 1 && sizeof kAckPrefix == kTokenPrefixLen + 1,
              "both prefixes are 0x01, a letter and '/'");

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

/// Points at the frame's bytes, copying them to aligned storage if needed.
const std::uint8_t* aligned(const zmq::message_t& m, std::vector<std::uint64_t>& copy) {
  const auto* p = static_cast<const std::uint8_t*>(m.data());
  if (!msgs::aligned_copy_needed(p)) return p;
  copy.resize((m.size() + 7) / 8);
  std::memcpy(copy.data(), p, m.size());
  return reinterpret_cast<const std::uint8_t*>(copy.data());
}

template <class T>
const T* verified_root(const zmq::message_t& m, std::vector<std::uint64_t>& copy) {
  const auto* p = aligned(m, copy);
  if (!msgs::verify<T>(p, m.size())) return nullptr;
  return flatbuffers::GetRoot<T>(p);
}
}  // namespace

zmq::context_t& context() {
  static zmq::context_t ctx(1);
  return ctx;
}

std::uint64_t random_instance() {
  static thread_local std::mt19937_64 rng(std::random_device{}() ^ static_cast<std::uint64_t>(now_ns()));
  std::uint64_t v = 0;
  while (v == 0) v = rng();
  return v;
}

std::string token_owner(const std::string& token) {
  if (token.size() < kTokenPrefixLen || token.compare(0, kTokenPrefixLen, kTokenPrefix) != 0) return {};
  std::string rest = token.substr(kTokenPrefixLen);
  const auto slash = rest.rfind('/');
  return slash == std::string::npos ? rest : rest.substr(0, slash);
}

// ---- subscriber -----------------------------------------------------------------------------

TopicSubscriber::TopicSubscriber(std::string topic, const std::string& endpoint, std::string expected_type,
                                 std::string owner, int rcvhwm)
    : topic_(std::move(topic)),
      expected_type_(std::move(expected_type)),
      token_(std::string(kTokenPrefix) + owner + "/" + hex(random_instance())),
      socket_(context(), zmq::socket_type::sub) {
  if (!expected_type_.empty()) expected_hash_ = msgs::schema_hash(expected_type_);
  socket_.set(zmq::sockopt::rcvhwm, rcvhwm);
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::reconnect_ivl, 100);
  socket_.set(zmq::sockopt::reconnect_ivl_max, 1000);
  socket_.set(zmq::sockopt::subscribe, topic_);
  socket_.set(zmq::sockopt::subscribe, token_);
  socket_.connect(endpoint);
}

TopicSubscriber::~TopicSubscriber() = default;

void TopicSubscriber::detach() {
  if (detached_) return;
  detached_ = true;
  socket_.set(zmq::sockopt::unsubscribe, token_);
  socket_.set(zmq::sockopt::unsubscribe, topic_);
}

Event TopicSubscriber::reject(std::string reason) {
  ++rejected;
  Event e;
  e.kind = EventKind::Rejected;
  e.reason = std::move(reason);
  return e;
}

bool TopicSubscriber::note_instance(std::uint64_t instance) {
  if (instance == instance_) return false;
  const bool restarted = instance_ != 0;
  instance_ = instance;
  have_seq_ = false;
  ended_ = false;
  if (end_expected_ && instance != end_instance_) end_expected_ = false;  // a newer instance speaks
  if (restarted) ++restarts;
  return restarted;
}

void TopicSubscriber::expect_end(std::uint64_t instance, std::uint64_t total, double quiet_s) {
  if (ended_ && instance == instance_) return;
  end_expected_ = true;
  end_instance_ = instance;
  end_total_ = total;
  end_noted_ns_ = now_ns();
  end_quiet_ns_ = s_to_ns(quiet_s);
}

std::optional<Event> TopicSubscriber::expected_end_if_due() {
  if (!end_expected_) return std::nullopt;
  if (ended_ && instance_ == end_instance_) {
    end_expected_ = false;
    return std::nullopt;
  }
  const bool same = instance_ == end_instance_;
  const bool complete = same && have_seq_ && next_seq_ >= end_total_;
  if (!complete && now_ns() - std::max(last_receive_ns_, end_noted_ns_) < end_quiet_ns_) return std::nullopt;
  Event e;
  e.kind = EventKind::EndOfStream;
  e.publisher_seq = end_total_;
  e.announced = true;
  e.upstream_restarted = note_instance(end_instance_);
  // Nothing of an instance never heard from arrived; else what is missing after the last received.
  const std::uint64_t got = same && have_seq_ ? next_seq_ : 0;
  if (end_total_ > got) {
    e.gap = end_total_ - got;
    drops += e.gap;
  }
  end_expected_ = false;
  ended_ = true;
  return e;
}

std::optional<Event> TopicSubscriber::receive() {
  for (;;) {
    bool skipped = false;
    auto e = receive_one(skipped);
    if (!skipped) return e;
  }
}

std::optional<Event> TopicSubscriber::receive_one(bool& skipped) {
  zmq::message_t frames[3];
  std::size_t n = 0;
  bool more = true;
  std::size_t total = 0;
  while (more) {
    zmq::message_t m;
    const auto r = socket_.recv(m, n == 0 ? zmq::recv_flags::dontwait : zmq::recv_flags::none);
    if (!r) return expected_end_if_due();  // nothing pending (only possible for the first frame)
    if (n == 0) last_receive_ns_ = now_ns();
    more = m.more();
    if (n < 3) frames[n] = std::move(m);
    ++n;
    ++total;
  }
  if (total < 2 || total > 3)
    return reject("message with " + std::to_string(total) + " frame(s) on '" + topic_ + "' (expected 2 or 3)");
  const std::string_view first(static_cast<const char*>(frames[0].data()), frames[0].size());

  if (total == 2) {
    std::vector<std::uint64_t> copy;
    if (first.size() >= kTokenPrefixLen && first.compare(0, kTokenPrefixLen, kTokenPrefix) == 0) {
      if (first != token_) {  // another subscriber's greeting (a prefix match)
        skipped = true;
        return std::nullopt;
      }
      const auto* w = verified_root<msgs::Welcome>(frames[1], copy);
      if (!w || !w->topic() || !w->type_name() || !w->publisher()) return reject("corrupt welcome on '" + topic_ + "'");
      Event e;
      e.kind = EventKind::Welcome;
      e.publisher = w->publisher()->str();
      e.type_name = w->type_name()->str();
      e.publisher_seq = w->next_seq();
      e.upstream_restarted = note_instance(w->instance());
      if (!expected_type_.empty() && (e.type_name != expected_type_ || w->schema_hash() != expected_hash_)) {
        return reject(
            e.type_name != expected_type_
                ? "'" + topic_ + "' publishes " + e.type_name + " but this subscriber expects " + expected_type_
                : "'" + topic_ + "' publishes " + e.type_name + " from a different schema version (hash mismatch)");
      }
      welcomed_ = true;
      if (!have_seq_) {
        next_seq_ = w->next_seq();
        have_seq_ = true;
      }
      return e;
    }
    if (first != topic_) return reject("message for topic '" + std::string(first) + "' arrived on '" + topic_ + "'");
    const auto* eos = verified_root<msgs::EndOfStream>(frames[1], copy);
    if (!eos) return reject("corrupt end-of-stream on '" + topic_ + "'");
    if (ended_ && eos->instance() == instance_) {  // the publisher repeats it until it is acknowledged
      skipped = true;
      return std::nullopt;
    }
    Event e;
    e.kind = EventKind::EndOfStream;
    e.publisher_seq = eos->messages();
    e.upstream_restarted = note_instance(eos->instance());
    if (have_seq_ && eos->messages() > next_seq_) {
      e.gap = eos->messages() - next_seq_;
      drops += e.gap;
    }
    ended_ = true;
    end_expected_ = false;
    // Tell the publisher this subscriber has read its whole stream (it waits for that on exit).
    socket_.set(zmq::sockopt::subscribe,
                std::string(kAckPrefix) + token_.substr(kTokenPrefixLen) + "/" + hex(eos->instance()));
    return e;
  }

  if (first != topic_) return reject("message for topic '" + std::string(first) + "' arrived on '" + topic_ + "'");
  auto rx = std::make_unique<Received>();
  rx->receive_ns = now_ns();
  rx->topic = topic_;
  rx->envelope_frame = std::move(frames[1]);
  rx->payload_frame = std::move(frames[2]);
  rx->envelope_bytes = aligned(rx->envelope_frame, rx->envelope_copy);
  rx->envelope_size = rx->envelope_frame.size();
  if (!msgs::verify<msgs::Envelope>(rx->envelope_bytes, rx->envelope_size))
    return reject("truncated or corrupt envelope on '" + topic_ + "'");
  const auto* env = flatbuffers::GetRoot<msgs::Envelope>(rx->envelope_bytes);
  if (!env->type_name() || !env->origin()) return reject("envelope without type or origin on '" + topic_ + "'");
  const std::string_view type = env->type_name()->string_view();
  if (!expected_type_.empty()) {
    if (type != expected_type_)
      return reject("wrong type on '" + topic_ + "': expected " + expected_type_ + ", got " + std::string(type));
    if (env->schema_hash() != expected_hash_)
      return reject("schema hash mismatch for " + std::string(type) + " on '" + topic_ +
                    "' (the publisher was built from a different schema version)");
  } else {
    const auto local = msgs::schema_hash(type);
    if (local == 0) return reject("unknown message type '" + std::string(type) + "' on '" + topic_ + "'");
    if (env->schema_hash() != local)
      return reject("schema hash mismatch for " + std::string(type) + " on '" + topic_ + "'");
  }
  rx->payload = aligned(rx->payload_frame, rx->payload_copy);
  rx->payload_size = rx->payload_frame.size();
  const bool ok =
      verify_ ? verify_(rx->payload, rx->payload_size) : msgs::verify_by_name(type, rx->payload, rx->payload_size);
  if (!ok) return reject("payload on '" + topic_ + "' failed verification as " + std::string(type));
  rx->envelope = env;

  Event e;
  e.kind = EventKind::Data;
  e.upstream_restarted = note_instance(env->instance());
  const auto seq = env->seq();
  if (have_seq_ && seq > next_seq_) {
    e.gap = seq - next_seq_;
    drops += e.gap;
  } else if (have_seq_ && seq < next_seq_) {
    return reject("sequence number went backwards on '" + topic_ + "' (" + std::to_string(seq) + " after " +
                  std::to_string(next_seq_ - 1) + ")");
  }
  next_seq_ = seq + 1;
  have_seq_ = true;
  welcomed_ = true;  // data proves the connection too
  ++messages;
  bytes += rx->payload_size;
  e.data = std::move(rx);
  return e;
}

// ---- publisher ------------------------------------------------------------------------------

TopicPublisher::TopicPublisher(std::string topic, const std::string& bind_endpoint, std::string type_name,
                               std::string origin, std::uint64_t instance, std::vector<std::string> expected,
                               int sndhwm)
    : topic_(std::move(topic)),
      type_name_(std::move(type_name)),
      hash_(msgs::schema_hash(type_name_)),
      origin_(std::move(origin)),
      instance_(instance),
      expected_(std::move(expected)),
      socket_(context(), zmq::socket_type::xpub) {
  socket_.set(zmq::sockopt::xpub_verbose, 1);
  socket_.set(zmq::sockopt::sndhwm, sndhwm);
  socket_.set(zmq::sockopt::linger, 1000);
  socket_.bind(bind_endpoint);
}

TopicPublisher::~TopicPublisher() = default;

bool TopicPublisher::handle_subscriptions() {
  bool changed = false;
  for (;;) {
    zmq::message_t m;
    if (!socket_.recv(m, zmq::recv_flags::dontwait)) break;
    if (m.size() < 1) continue;
    const auto* p = static_cast<const char*>(m.data());
    const bool subscribe = p[0] == 1;
    const std::string body(p + 1, m.size() - 1);
    if (subscribe && body.compare(0, kTokenPrefixLen, kAckPrefix) == 0) {
      const auto slash = body.rfind('/');
      if (slash != std::string::npos && slash > kTokenPrefixLen && body.substr(slash + 1) == hex(instance_))
        acknowledged_.insert(kTokenPrefix + body.substr(kTokenPrefixLen, slash - kTokenPrefixLen));
      continue;
    }
    if (body.size() < kTokenPrefixLen || body.compare(0, kTokenPrefixLen, kTokenPrefix) != 0) continue;
    if (subscribe) {
      if (tokens_.insert(body).second) {
        attached_.insert(token_owner(body));
        changed = true;
      }
      greet(body);  // also on a repeated subscription: the subscriber may have reconnected
    } else if (tokens_.erase(body)) {
      attached_.erase(attached_.find(token_owner(body)));
      acknowledged_.erase(body);
      changed = true;
    }
  }
  return changed;
}

void TopicPublisher::greet(const std::string& token) {
  flatbuffers::FlatBufferBuilder fbb(256);
  fbb.Finish(
      msgs::CreateWelcomeDirect(fbb, topic_.c_str(), type_name_.c_str(), hash_, origin_.c_str(), instance_, seq_));
  // Never blocks: after the end of stream the socket refuses rather than drops (xpub_nodrop).
  if (!socket_.send(zmq::buffer(token), zmq::send_flags::sndmore | zmq::send_flags::dontwait)) return;
  socket_.send(zmq::buffer(fbb.GetBufferPointer(), fbb.GetSize()), zmq::send_flags::dontwait);
}

std::size_t TopicPublisher::unacknowledged() const {
  std::size_t n = 0;
  for (const auto& t : tokens_) n += acknowledged_.count(t) ? 0 : 1;
  return n;
}

bool TopicPublisher::all_expected_attached() const {
  for (const auto& e : expected_)
    if (!attached_.count(e)) return false;
  return true;
}

std::vector<std::string> TopicPublisher::missing() const {
  std::vector<std::string> out;
  for (const auto& e : expected_)
    if (!attached_.count(e)) out.push_back(e);
  return out;
}

void TopicPublisher::send(zmq::message_t&& payload, std::int64_t source_ns) {
  env_builder_.Clear();
  const auto publish = now_ns();
  env_builder_.Finish(msgs::CreateEnvelope(env_builder_, env_builder_.CreateString(type_name_), hash_, seq_, source_ns,
                                           publish, env_builder_.CreateString(origin_), instance_));
  const std::size_t size = payload.size();
  socket_.send(zmq::buffer(topic_), zmq::send_flags::sndmore);
  socket_.send(zmq::buffer(env_builder_.GetBufferPointer(), env_builder_.GetSize()), zmq::send_flags::sndmore);
  socket_.send(payload, zmq::send_flags::none);
  if (!all_expected_attached()) ++drops;
  ++seq_;
  ++messages;
  bytes += size;
}

void TopicPublisher::send_copy(const std::uint8_t* data, std::size_t size, std::int64_t source_ns) {
  send(zmq::message_t(data, size), source_ns);
}

bool TopicPublisher::send_end_of_stream() {
  // With xpub_nodrop the socket answers EAGAIN instead of dropping when a subscriber's queue is
  // at the high-water mark; the first frame decides for the whole message.
  socket_.set(zmq::sockopt::xpub_nodrop, 1);
  flatbuffers::FlatBufferBuilder fbb(128);
  fbb.Finish(msgs::CreateEndOfStreamDirect(fbb, topic_.c_str(), instance_, seq_));
  if (!socket_.send(zmq::buffer(topic_), zmq::send_flags::sndmore | zmq::send_flags::dontwait)) return false;
  socket_.send(zmq::buffer(fbb.GetBufferPointer(), fbb.GetSize()), zmq::send_flags::dontwait);
  return true;
}

}  // namespace fires::runtime
