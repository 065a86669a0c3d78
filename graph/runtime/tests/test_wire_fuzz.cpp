// Untrusted input on a real ZeroMQ socket: ≥ 100k random, truncated, corrupted and wrong-type
// messages reach a TopicSubscriber; every bad one is rejected and counted, every good one
// delivered in order, nothing crashes (the CI also runs this under ASan+UBSan).
#include <doctest/doctest.h>

#include <random>

#include "fires/msgs/schema.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/runtime/wire.hpp"
#include "fires/test/support.hpp"

namespace m = fires::msgs;
using namespace fires;
using namespace fires::runtime;

namespace {

std::vector<std::uint8_t> finished(flatbuffers::FlatBufferBuilder& b) {
  return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}

std::vector<std::uint8_t> envelope(const std::string& type, std::uint64_t hash, std::uint64_t seq,
                                   std::uint64_t instance) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(m::CreateEnvelopeDirect(b, type.c_str(), hash, seq, 1, 2, "fuzz", instance));
  return finished(b);
}

std::vector<std::uint8_t> counter(std::uint64_t v) {
  flatbuffers::FlatBufferBuilder b;
  b.Finish(m::CreateCounter(b, v, v, 0));
  return finished(b);
}

std::vector<std::uint8_t> pose() {
  flatbuffers::FlatBufferBuilder b;
  m::Vec3 tip(0, 0, 1);
  m::PenPoseBuilder pb(b);
  pb.add_tip(&tip);
  b.Finish(pb.Finish());
  return finished(b);
}

}  // namespace

TEST_CASE("a subscriber rejects and counts every bad buffer among 100k") {
  test::TempDir dir;
  const std::string ep = "ipc://" + dir.path() + "/fuzz";
  const std::string topic = "src/out";
  zmq::socket_t pub(runtime::context(), zmq::socket_type::xpub);
  pub.set(zmq::sockopt::sndhwm, 0);
  pub.bind(ep);
  runtime::TopicSubscriber sub(topic, ep, "fires.msgs.Counter", "fuzz/in", 0);
  sub.set_verifier(&m::verify<m::Counter>);
  // Wait until the subscription reached the publisher.
  {
    zmq::message_t s;
    REQUIRE(pub.recv(s));  // topic subscription
    REQUIRE(pub.recv(s));  // token subscription
  }

  const std::uint64_t instance = 0xabcdef;
  const auto hash = m::schema_hash("fires.msgs.Counter");
  const auto pose_bytes = pose();
  std::mt19937_64 rng(2024);
  auto random_bytes = [&](std::size_t max) {
    std::vector<std::uint8_t> v(rng() % (max + 1));
    for (auto& b : v) b = static_cast<std::uint8_t>(rng());
    return v;
  };
  auto send = [&](const std::vector<std::vector<std::uint8_t>>& frames) {
    for (std::size_t i = 0; i < frames.size(); ++i)
      pub.send(zmq::buffer(frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  };
  const std::vector<std::uint8_t> topic_frame(topic.begin(), topic.end());

  const int total = 100'000;
  std::uint64_t valid = 0, bad = 0, received_valid = 0, rejected_seen = 0;
  std::uint64_t expected_value = 0;
  bool order_ok = true;
  auto drain = [&] {
    while (auto ev = sub.receive()) {
      if (ev->kind == runtime::EventKind::Data) {
        const auto* c = flatbuffers::GetRoot<m::Counter>(ev->data->payload);
        order_ok &= c->value() == expected_value++ && ev->gap == 0;
        ++received_valid;
      } else if (ev->kind == runtime::EventKind::Rejected) {
        ++rejected_seen;
        CHECK_FALSE(ev->reason.empty());
      }
    }
  };
  for (int i = 0; i < total; ++i) {
    const int kind = static_cast<int>(rng() % 10);
    switch (kind) {
      case 0: {  // random frame count, random bodies, right topic
        std::vector<std::vector<std::uint8_t>> f{topic_frame};
        const int n = 1 + static_cast<int>(rng() % 4);
        for (int k = 0; k < n; ++k) f.push_back(random_bytes(300));
        if (f.size() == 3) f[1] = random_bytes(64);  // a random envelope, never valid
        send(f);
        ++bad;
        break;
      }
      case 1:  // random envelope and payload
        send({topic_frame, random_bytes(200), random_bytes(200)});
        ++bad;
        break;
      case 2: {  // valid envelope, truncated payload
        auto p = counter(1);
        p.resize(rng() % (p.size() - 7));  // lose data, not just trailing padding
        send({topic_frame, envelope("fires.msgs.Counter", hash, valid, instance), p});
        ++bad;
        break;
      }
      case 3:  // wrong type
        send({topic_frame, envelope("fires.msgs.PenPose", m::schema_hash("fires.msgs.PenPose"), valid, instance),
              pose_bytes});
        ++bad;
        break;
      case 4:  // wrong schema hash
        send({topic_frame, envelope("fires.msgs.Counter", hash ^ 1, valid, instance), counter(1)});
        ++bad;
        break;
      case 5: {  // truncated envelope
        auto e = envelope("fires.msgs.Counter", hash, valid, instance);
        e.resize(rng() % (e.size() - 7));
        send({topic_frame, e, counter(1)});
        ++bad;
        break;
      }
      case 6: {  // envelope with bit flips in its offsets region (first 16 bytes)
        auto e = envelope("fires.msgs.Counter", hash, valid, instance);
        e[rng() % 16] ^= 0x80;
        // Some flips leave a valid envelope (e.g. in padding); send only those that break it.
        std::vector<std::uint64_t> al((e.size() + 7) / 8);
        std::memcpy(al.data(), e.data(), e.size());
        const bool still_valid = m::verify<m::Envelope>(reinterpret_cast<const std::uint8_t*>(al.data()), e.size()) &&
                                 flatbuffers::GetRoot<m::Envelope>(al.data())->type_name() &&
                                 flatbuffers::GetRoot<m::Envelope>(al.data())->origin();
        if (still_valid) break;
        send({topic_frame, e, counter(1)});
        ++bad;
        break;
      }
      case 7: {  // another topic sharing our prefix
        std::vector<std::uint8_t> other = topic_frame;
        other.push_back('x');
        send({other, envelope("fires.msgs.Counter", hash, valid, instance), counter(valid)});
        ++bad;
        break;
      }
      default:  // valid, in sequence
        send({topic_frame, envelope("fires.msgs.Counter", hash, valid, instance), counter(valid)});
        ++valid;
        break;
    }
    if (i % 500 == 0) drain();
  }
  // Let the last messages arrive.
  const auto deadline = now_ns() + 5'000'000'000;
  while ((received_valid < valid || rejected_seen < bad) && now_ns() < deadline) {
    zmq::pollitem_t item{sub.socket().handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(50));
    drain();
  }
  INFO("valid ", valid, " bad ", bad);
  CHECK(valid + bad >= 90'000);
  CHECK(received_valid == valid);
  CHECK(sub.messages == valid);
  CHECK(rejected_seen == bad);
  CHECK(sub.rejected == bad);
  CHECK(sub.drops == 0);
  CHECK(order_ok);
}
