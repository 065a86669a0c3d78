// fires/runtime/wire.hpp — one topic on the wire: a publisher (ZeroMQ XPUB) and a subscriber
// (SUB) with the runtime's handshake, verification and loss accounting. Used by the node
// runtime and by tools (tap, record, replay, benchmarks) that are not nodes.
//
// Wire format (multipart): data = [topic][Envelope][payload]; a publisher greets every new
// subscriber with [0x01 "w/" token][Welcome] (the subscriber subscribes to its own token, so
// only it receives the greeting) and ends a clean stream with [topic][EndOfStream].
//
// End of stream under backpressure (docs/runtime.md): data is dropped at the high-water mark
// (the receiver counts the sequence gap), but the end of stream is not — it waits for room behind
// the last data message. A subscriber that reads it subscribes to an acknowledgement token
// [0x01 "a/" token "/" publisher instance], which reaches the publisher on the subscription
// channel: the publisher knows when every subscriber has read its whole stream. If one never
// does, the launcher tells it the publisher's final count (expect_end) and the stream ends with
// the missing messages counted. The end is repeated until acknowledged (see send_end_of_stream).
//
// The greeting solves ZeroMQ's slow-joiner problem: the publisher learns exactly which expected
// subscribers are attached (their tokens arrive as subscriptions), and a subscriber knows its
// connection is live when its Welcome arrives. Sources start only when all of them are.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "fires/msgs/messages.hpp"

namespace fires::runtime {

/// Process-wide ZeroMQ context.
zmq::context_t& context();

/// Random non-zero 64-bit id for a publisher/subscriber instance.
std::uint64_t random_instance();

/// A verified data message that owns its frames.
struct Received {
  std::string topic;
  zmq::message_t envelope_frame;
  zmq::message_t payload_frame;
  /// Holds an aligned copy when a frame's bytes were not 8-byte aligned.
  std::vector<std::uint64_t> envelope_copy, payload_copy;
  const msgs::Envelope* envelope = nullptr;
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
  const std::uint8_t* envelope_bytes = nullptr;
  std::size_t envelope_size = 0;
  std::int64_t receive_ns = 0;
};

enum class EventKind { Data, Welcome, EndOfStream, Rejected };

struct Event {
  EventKind kind = EventKind::Rejected;
  std::unique_ptr<Received> data;
  /// Messages known lost just before this data message (sequence gap).
  std::uint64_t gap = 0;
  /// The publisher instance changed (it restarted) with this event.
  bool upstream_restarted = false;
  /// Welcome: publisher node id and the stream's type.
  std::string publisher;
  std::string type_name;
  /// Rejected: why, in one sentence.
  std::string reason;
  /// Welcome: the publisher's next sequence number; EndOfStream: the messages it sent in total.
  std::uint64_t publisher_seq = 0;
  /// EndOfStream: made by the subscriber from the launcher's announcement (expect_end), because
  /// the publisher's own end of stream did not arrive.
  bool announced = false;
};

/// Subscriber side of one topic.
class TopicSubscriber {
 public:
  using VerifyFn = bool (*)(const std::uint8_t*, std::size_t);

  /// topic: "node/output"; endpoint: connect address; expected_type: fully qualified type, or ""
  /// to accept any known type (tools); token_owner: "node/input" identifying this subscriber.
  TopicSubscriber(std::string topic, const std::string& endpoint, std::string expected_type, std::string token_owner,
                  int rcvhwm = 1000);
  ~TopicSubscriber();
  TopicSubscriber(const TopicSubscriber&) = delete;
  TopicSubscriber& operator=(const TopicSubscriber&) = delete;

  /// Verifier for the expected type (faster than reflection); optional.
  void set_verifier(VerifyFn fn) { verify_ = fn; }

  zmq::socket_t& socket() { return socket_; }
  const std::string& topic() const { return topic_; }
  const std::string& expected_type() const { return expected_type_; }

  /// Receives and classifies one pending message without blocking; nullopt when none.
  std::optional<Event> receive();

  /// The publisher `instance` finished normally after sending `total` messages (the launcher's
  /// word, from the publisher's final statistics). If the stream's own end never arrives,
  /// receive() ends it: at once when every message up to `total` arrived, else once the socket
  /// has given nothing for `quiet_s`; the missing messages are the end's gap (counted in drops).
  /// Ignored when that instance's stream already ended.
  void expect_end(std::uint64_t instance, std::uint64_t total, double quiet_s);
  /// An expected end (expect_end) is still to come: call receive() now and then even when the
  /// socket is silent.
  bool end_expected() const { return end_expected_; }

  /// Leaves the topic as closing the socket would (unsubscribes the topic and this subscriber's
  /// token): the publisher stops sending to it and no longer waits for its acknowledgement. For
  /// an owner that will not read again but keeps the object (a Node whose run() returned).
  void detach();

  bool welcomed() const { return welcomed_; }
  bool ended() const { return ended_; }
  std::uint64_t publisher_instance() const { return instance_; }

  // Counters over the subscriber's life.
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::uint64_t drops = 0;
  std::uint64_t rejected = 0;
  std::uint32_t restarts = 0;

 private:
  Event reject(std::string reason);
  /// One message; `skipped` when it was one to pass over (another's greeting, a repeated end).
  std::optional<Event> receive_one(bool& skipped);
  bool note_instance(std::uint64_t instance);
  /// The end announced by expect_end, when it is due.
  std::optional<Event> expected_end_if_due();

  std::string topic_;
  std::string expected_type_;
  std::uint64_t expected_hash_ = 0;
  std::string token_;
  bool detached_ = false;
  zmq::socket_t socket_;
  VerifyFn verify_ = nullptr;
  bool welcomed_ = false;
  bool ended_ = false;
  std::uint64_t instance_ = 0;
  std::uint64_t next_seq_ = 0;
  bool have_seq_ = false;
  std::int64_t last_receive_ns_ = 0;
  bool end_expected_ = false;
  std::uint64_t end_instance_ = 0, end_total_ = 0;
  std::int64_t end_noted_ns_ = 0, end_quiet_ns_ = 0;
};

/// Publisher side of one topic.
class TopicPublisher {
 public:
  /// expected: subscribers the graph wires to this topic, as "node/input".
  TopicPublisher(std::string topic, const std::string& bind_endpoint, std::string type_name, std::string origin,
                 std::uint64_t instance, std::vector<std::string> expected, int sndhwm = 1000);
  ~TopicPublisher();
  TopicPublisher(const TopicPublisher&) = delete;
  TopicPublisher& operator=(const TopicPublisher&) = delete;

  zmq::socket_t& socket() { return socket_; }
  const std::string& topic() const { return topic_; }
  const std::string& type_name() const { return type_name_; }

  /// Reads pending subscription messages and greets new subscribers. Call when the socket is
  /// readable. Returns true when the set of attached subscribers changed.
  bool handle_subscriptions();

  /// Sends one payload (a finished FlatBuffer of type_name()) with a fresh envelope.
  void send(zmq::message_t&& payload, std::int64_t source_ns);
  /// Copies the bytes into a message and sends it.
  void send_copy(const std::uint8_t* data, std::size_t size, std::int64_t source_ns);
  /// Queues the clean end of the stream behind everything sent before it; false (nothing sent)
  /// while a subscriber's queue is at the high-water mark. ZeroMQ still drops it silently for a
  /// subscriber whose queue overflowed and has not drained below half since (it skips such queues
  /// without refusing), so a publisher repeats it until every subscriber acknowledges it
  /// (unacknowledged() == 0); subscribers pass over the repeats.
  bool send_end_of_stream();
  /// Attached subscribers that have not acknowledged reading this publisher's end of stream.
  std::size_t unacknowledged() const;
  /// How long closing the socket may wait to hand over what is still queued, milliseconds.
  void set_linger(int ms) { socket_.set(zmq::sockopt::linger, ms); }

  bool all_expected_attached() const;
  /// Expected subscribers not attached yet.
  std::vector<std::string> missing() const;
  std::size_t attached_count() const { return attached_.size(); }
  std::size_t expected_count() const { return expected_.size(); }
  std::uint64_t next_seq() const { return seq_; }

  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  /// Messages sent while an expected subscriber was not attached (lost for it).
  std::uint64_t drops = 0;

 private:
  void greet(const std::string& token);

  std::string topic_;
  std::string type_name_;
  std::uint64_t hash_;
  std::string origin_;
  std::uint64_t instance_;
  std::vector<std::string> expected_;
  std::multiset<std::string> attached_;  // "node/input" of attached subscribers (tokens)
  std::set<std::string> tokens_;
  std::set<std::string> acknowledged_;  // tokens whose subscriber read the end of stream
  zmq::socket_t socket_;
  std::uint64_t seq_ = 0;
  flatbuffers::FlatBufferBuilder env_builder_{256};
};

/// Owner ("node/input") encoded in a subscriber token.
std::string token_owner(const std::string& token);

}  // namespace fires::runtime
