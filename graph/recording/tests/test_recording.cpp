// The recording storage on its own (no ZeroMQ): round trip, accounting, merged read order,
// a writer killed with SIGKILL, and clear errors for files that are not recordings.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sqlite3.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <new>

#include "fires/msgs/schema.hpp"
#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "fires/test/support.hpp"

using namespace fires;
using namespace fires::runtime;
namespace fs = std::filesystem;

namespace {

recording::TopicDecl decl(const std::string& name) {
  recording::TopicDecl t;
  t.name = name;
  t.type = "fires.msgs.Counter";
  t.schema_hash = msgs::schema_hash(t.type);
  t.schema = msgs::schema_text(t.type);
  t.publisher = name.substr(0, name.find('/'));
  return t;
}

/// A message whose bytes live in a shared vector (the owner).
recording::PendingMessage message(int topic, std::uint64_t seq, std::int64_t t, std::size_t size) {
  auto bytes = std::make_shared<std::vector<std::uint8_t>>(size + 16);
  for (std::size_t i = 0; i < bytes->size(); ++i) (*bytes)[i] = static_cast<std::uint8_t>(seq * 31 + i);
  recording::PendingMessage m;
  m.topic = topic;
  m.seq = seq;
  m.source_ns = t - 1000;
  m.publish_ns = t;
  m.receive_ns = t + 500;
  m.envelope = {bytes->data(), 16};
  m.payload = {bytes->data() + 16, size};
  m.owner = bytes;
  return m;
}

}  // namespace

TEST_CASE("a recording round-trips messages, topics, meta and the recorder's accounting") {
  test::TempDir dir;
  const std::string path = dir / "r.db";
  {
    recording::AsyncRecordingWriter w(path);
    w.set_meta("graph", "demo");
    const int a = w.add_topic(decl("counter/out"));
    const int b = w.add_topic(decl("cam/frame"));
    for (std::uint64_t i = 0; i < 300; ++i) {
      REQUIRE(w.push(message(a, i, 1'000'000 + static_cast<std::int64_t>(i) * 2000, 40)));
      if (i % 3 == 0)
        REQUIRE(w.push(message(b, i / 3, 1'000'000 + static_cast<std::int64_t>(i) * 2000 + 1000, 300'000)));
    }
    w.note_lost(a, 2);
    w.note_rejected(b, 3);
    w.note_published(a, 302);
    w.finish();
  }
  CHECK_FALSE(fs::exists(path + "-wal"));  // folded into the database at finish
  {
    // A finished recording is no longer in WAL mode: reading it leaves no -wal / -shm beside it.
    recording::RecordingReader first(path);
    CHECK(first.topics().size() == 2);
  }
  CHECK_FALSE(fs::exists(path + "-wal"));
  CHECK_FALSE(fs::exists(path + "-shm"));
  recording::RecordingReader r(path);
  REQUIRE(r.topics().size() == 2);
  CHECK(r.find_topic("cam/frame")->decl.schema.find("table Counter") != std::string::npos);
  CHECK(r.find_topic("counter/out")->decl.publisher == "counter");
  const auto s = r.summarize();
  CHECK(s.closed_cleanly);
  CHECK(s.meta.at("graph") == "demo");
  CHECK(s.messages == 400);
  REQUIRE(s.topics.size() == 2);
  const auto& ta = s.topics[0];
  CHECK(ta.topic.decl.name == "counter/out");
  CHECK(ta.messages == 300);
  CHECK(ta.bytes == 300 * 40);
  CHECK(ta.first_seq == 0);
  CHECK(ta.last_seq == 299);
  CHECK(ta.gaps == 0);
  REQUIRE(ta.recorder);
  CHECK(ta.recorder->stored == 300);
  CHECK(ta.recorder->lost == 2);
  CHECK(ta.recorder->published == 302u);
  CHECK_FALSE(s.topics[1].recorder->published);
  CHECK(s.topics[1].recorder->rejected == 3);
  CHECK(s.topics[1].bytes == 100u * 300'000u);
  CHECK(ta.rate_hz() == doctest::Approx(500e3).epsilon(0.01));  // 2 µs apart

  // Merged read: publish order across topics, bytes intact.
  auto cur = r.read({1, 2}, 0, INT64_MAX);
  recording::MessageView v;
  std::int64_t last = 0;
  std::size_t n = 0, big = 0;
  while (cur.next(v)) {
    CHECK(v.publish_ns >= last);
    last = v.publish_ns;
    const auto expect = message(v.topic, v.seq, v.publish_ns, v.payload.size());
    CHECK(std::equal(v.payload.begin(), v.payload.end(), expect.payload.begin()));
    CHECK(v.receive_ns == v.publish_ns + 500);
    big += v.topic == 2;
    ++n;
  }
  CHECK(n == 400);
  CHECK(big == 100);
  // A time window.
  auto win = r.read({1}, 1'000'000 + 100 * 2000, 1'000'000 + 199 * 2000);
  n = 0;
  while (win.next(v)) ++n;
  CHECK(n == 100);
}

TEST_CASE("sequence gaps and restarts in the stored messages are found") {
  test::TempDir dir;
  const std::string path = dir / "gaps.db";
  {
    recording::AsyncRecordingWriter w(path);
    const int a = w.add_topic(decl("src/out"));
    std::int64_t t = 1000;
    for (std::uint64_t s : {0, 1, 2, 5, 6, 10, 0, 1}) REQUIRE(w.push(message(a, s, t += 1000, 8)));
    w.finish();
  }
  const auto s = recording::RecordingReader(path).summarize();
  REQUIRE(s.topics.size() == 1);
  CHECK(s.topics[0].gaps == 2);     // 2→5, 6→10
  CHECK(s.topics[0].missing == 5);  // 3,4 and 7,8,9
  CHECK(s.topics[0].restarts == 1);
  CHECK(s.topics[0].first_seq == 0);
  CHECK(s.topics[0].last_seq == 1);
}

TEST_CASE("a full queue drops and counts instead of blocking") {
  test::TempDir dir;
  recording::WriterOptions o;
  o.max_queue_bytes = 1 << 20;  // 1 MiB: three 400 KB messages do not fit at once
  recording::AsyncRecordingWriter w(dir / "q.db", o);
  const int a = w.add_topic(decl("cam/frame"));
  int accepted = 0, refused = 0;
  for (int i = 0; i < 200; ++i)
    (w.push(message(a, static_cast<std::uint64_t>(i), 1000 + i, 400'000)) ? accepted : refused)++;
  w.finish();
  const auto c = w.counters().at("cam/frame");
  CHECK(c.stored == static_cast<std::uint64_t>(accepted));
  CHECK(c.overflow == static_cast<std::uint64_t>(refused));
  CHECK(c.stored + c.overflow == 200);
  const auto s = recording::RecordingReader(dir / "q.db").summarize();
  CHECK(s.topics[0].messages == static_cast<std::uint64_t>(accepted));
  CHECK(s.topics[0].recorder->overflow == static_cast<std::uint64_t>(refused));
}

TEST_CASE("a writer killed with SIGKILL leaves a readable file missing at most ~100 ms") {
  test::TempDir dir;
  const std::string path = dir / "killed.db";
  int pipefd[2];
  REQUIRE(::pipe(pipefd) == 0);
  // The publish time of the child's last push, shared with this process: the loss is measured
  // against what the writer was handed, so a stall of the pushing thread itself (a loaded machine)
  // is not counted as data the writer lost.
  void* shared =
      ::mmap(nullptr, sizeof(std::atomic<std::int64_t>), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  REQUIRE(shared != MAP_FAILED);
  auto* last_pushed = new (shared) std::atomic<std::int64_t>(0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Child: write 1 kHz small messages plus 100 Hz 300 KB ones until killed.
    ::close(pipefd[0]);
    recording::AsyncRecordingWriter w(path);
    const int a = w.add_topic(decl("src/out"));
    const int b = w.add_topic(decl("cam/frame"));
    const char ready = 1;
    (void)!::write(pipefd[1], &ready, 1);
    for (std::uint64_t i = 0;; ++i) {
      const auto t = now_ns();
      w.push(message(a, i, t, 64));
      if (i % 10 == 0) w.push(message(b, i / 10, t, 300'000));
      last_pushed->store(t);
      ::usleep(1000);
    }
  }
  ::close(pipefd[1]);
  char c = 0;
  REQUIRE(::read(pipefd[0], &c, 1) == 1);
  ::close(pipefd[0]);
  ::usleep(1'500'000);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  const std::int64_t killed_at = last_pushed->load();
  ::munmap(shared, sizeof(std::atomic<std::int64_t>));

  recording::RecordingReader r(path);
  const auto s = r.summarize();
  CHECK_FALSE(s.closed_cleanly);
  REQUIRE(s.topics.size() == 2);
  CHECK(s.topics[0].messages > 500);
  CHECK(s.topics[0].gaps == 0);
  const double missing_s = ns_to_s(killed_at - s.topics[0].last_publish_ns);
  MESSAGE("data pushed but missing after SIGKILL: " << missing_s * 1e3 << " ms");
  CHECK(missing_s <= 0.1);
  // The stats rows were committed with the messages they count.
  CHECK(s.topics[0].recorder->stored == s.topics[0].messages);
  CHECK(s.topics[1].recorder->stored == s.topics[1].messages);
}

TEST_CASE("files that are not recordings are refused with one clear sentence") {
  test::TempDir dir;
  auto error_of = [](const std::string& p) -> std::pair<recording::RecordingError::Kind, std::string> {
    try {
      recording::RecordingReader r(p);
      r.summarize();
    } catch (const recording::RecordingError& e) {
      return {e.kind, e.what()};
    }
    return {recording::RecordingError::Kind::Io, "no error"};
  };
  using K = recording::RecordingError::Kind;
  auto [k1, m1] = error_of(dir / "missing.db");
  CHECK(k1 == K::NotFound);
  CHECK(m1.find("no such file") != std::string::npos);

  test::write_file(dir / "text.db", "hello, this is not a database\n");
  auto [k2, m2] = error_of(dir / "text.db");
  CHECK(k2 == K::NotSqlite);
  CHECK(m2.find("not an SQLite database") != std::string::npos);

  {
    recording::AsyncRecordingWriter w(dir / "full.db");
    const int a = w.add_topic(decl("cam/frame"));
    for (int i = 0; i < 50; ++i) w.push(message(a, static_cast<std::uint64_t>(i), 1000 + i, 300'000));
    w.finish();
  }
  const auto size = fs::file_size(dir / "full.db");
  fs::copy_file(dir / "full.db", dir / "cut.db");
  fs::resize_file(dir / "cut.db", size / 2);
  auto [k3, m3] = error_of(dir / "cut.db");
  CHECK(k3 == K::Truncated);
  CHECK(m3.find("truncated") != std::string::npos);

  fs::copy_file(dir / "full.db", dir / "head.db");
  fs::resize_file(dir / "head.db", 60);
  CHECK(error_of(dir / "head.db").first == K::Truncated);

  // An SQLite database of something else.
  {
    sqlite3* db = nullptr;
    REQUIRE(sqlite3_open((dir / "other.db").c_str(), &db) == SQLITE_OK);
    REQUIRE(sqlite3_exec(db, "CREATE TABLE photos(id INTEGER PRIMARY KEY, data BLOB)", nullptr, nullptr, nullptr) ==
            SQLITE_OK);
    sqlite3_close(db);
  }
  auto [k4, m4] = error_of(dir / "other.db");
  CHECK(k4 == K::NotRecording);
  CHECK(m4.find("not a FIRES recording") != std::string::npos);

  // Refusing to overwrite, then overwriting on request.
  CHECK_THROWS_AS(recording::AsyncRecordingWriter(dir / "full.db"), recording::RecordingError);
  recording::WriterOptions o;
  o.overwrite = true;
  recording::AsyncRecordingWriter again(dir / "full.db", o);
  again.finish();
  CHECK(recording::RecordingReader(dir / "full.db").summarize().messages == 0);
}

TEST_CASE("a reopened recording (append) goes on in the same file: new segment, counts continue") {
  test::TempDir dir;
  const std::string path = dir / "resumed.db";
  constexpr std::uint64_t kInstance = 0xabcdef12345678;
  {
    recording::AsyncRecordingWriter w(path);
    CHECK(w.segment() == 1);
    const int a = w.add_topic(decl("src/out"));
    for (std::uint64_t i = 0; i < 100; ++i) {
      auto m = message(a, i, 1000 + static_cast<std::int64_t>(i), 32);
      m.instance = kInstance;
      w.push(std::move(m));
    }
    w.finish();
  }
  recording::WriterOptions o;
  o.append = true;
  {
    recording::AsyncRecordingWriter w(path, o);
    CHECK(w.segment() == 2);
    const auto pos = w.resumed_position("src/out");
    REQUIRE(pos);
    CHECK(pos->instance == kInstance);
    CHECK(pos->attach_seq == 0);
    CHECK(pos->next_seq == 100);
    CHECK_FALSE(pos->ended);
    CHECK_FALSE(w.resumed_position("other/out"));
    const int a = w.add_topic(decl("src/out"));
    CHECK(a == 1);  // the same topic keeps its id
    const int b = w.add_topic(decl("late/out"));
    CHECK(b == 2);
    // The publisher went on while no recorder ran: 150..199 arrive, 100..149 are counted lost.
    w.note_lost(a, 150 - pos->next_seq);
    for (std::uint64_t i = 150; i < 200; ++i) {
      auto m = message(a, i, 1000 + static_cast<std::int64_t>(i), 32);
      m.instance = kInstance;
      w.push(std::move(m));
    }
    w.note_published(a, 200);
    w.note_position(a, {kInstance, 0, 200, true});
    w.push(message(b, 0, 5000, 8));
    w.finish();
  }
  recording::RecordingReader r(path);
  const auto s = r.summarize();
  CHECK(s.closed_cleanly);
  CHECK(s.meta.at("segments") == "2");
  CHECK(s.meta.count("segment.1.started_ns") == 1);
  CHECK(s.meta.count("segment.2.started_ns") == 1);
  REQUIRE(s.topics.size() == 2);
  const auto& t = s.topics[0];
  CHECK(t.messages == 150);
  CHECK(t.gaps == 1);
  CHECK(t.missing == 50);
  REQUIRE(t.recorder);
  CHECK(t.recorder->stored == 150);
  CHECK(t.recorder->lost == 50);
  REQUIRE(t.recorder->published);
  CHECK(*t.recorder->published == 200);
  CHECK(t.recorder->stored + t.recorder->lost + t.recorder->overflow == *t.recorder->published);
  CHECK(s.topics[1].messages == 1);
  CHECK(r.integrity_problem().empty());
}

TEST_CASE("append refuses a file that is not a recording and leaves it untouched") {
  test::TempDir dir;
  test::write_file(dir / "text.db", "hello, this is not a database\n");
  recording::WriterOptions o;
  o.append = true;
  try {
    recording::AsyncRecordingWriter w(dir / "text.db", o);
    FAIL("appending to a text file was accepted");
  } catch (const recording::RecordingError& e) {
    CHECK(e.kind == recording::RecordingError::Kind::NotSqlite);
  }
  CHECK(test::read_file(dir / "text.db") == "hello, this is not a database\n");
  CHECK_FALSE(fs::exists(dir / "text.db-wal"));
  // Append to a missing file creates it.
  recording::AsyncRecordingWriter fresh(dir / "new.db", o);
  CHECK(fresh.segment() == 1);
  fresh.finish();
  CHECK(recording::RecordingReader(dir / "new.db").summarize().closed_cleanly);
}

TEST_CASE("a writer SIGKILLed mid-write leaves a readable file; reopened, its accounting continues exactly") {
  test::TempDir dir;
  const std::string path = dir / "killed-resumed.db";
  constexpr std::uint64_t kInstance = 0x5eed;
  int pipefd[2];
  REQUIRE(::pipe(pipefd) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // Child: 300 KB frames into a 2 MB queue (so some overflow), every 7th sequence number
    // skipped as lost before the recorder, until killed.
    ::close(pipefd[0]);
    recording::WriterOptions wo;
    wo.max_queue_bytes = 2 << 20;
    recording::AsyncRecordingWriter w(path, wo);
    const int a = w.add_topic(decl("cam/frame"));
    const char ready = 1;
    (void)!::write(pipefd[1], &ready, 1);
    for (std::uint64_t i = 0;; ++i) {
      if (i % 7 == 6) {
        w.note_lost(a, 1);
        continue;
      }
      auto m = message(a, i, now_ns(), 300'000);
      m.instance = kInstance;
      w.push(std::move(m));
      if (i % 4 == 0) ::usleep(500);
    }
  }
  ::close(pipefd[1]);
  char c = 0;
  REQUIRE(::read(pipefd[0], &c, 1) == 1);
  ::close(pipefd[0]);
  ::usleep(1'000'000);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));

  std::uint64_t stored_before = 0;
  {
    recording::RecordingReader r(path);
    CHECK(r.integrity_problem().empty());
    const auto s = r.summarize();
    CHECK_FALSE(s.closed_cleanly);
    REQUIRE(s.topics.size() == 1);
    REQUIRE(s.topics[0].recorder);
    stored_before = s.topics[0].messages;
    CHECK(stored_before > 10);
    CHECK(s.topics[0].recorder->stored == stored_before);
  }
  recording::WriterOptions o;
  o.append = true;
  recording::AsyncRecordingWriter w(path, o);
  const auto pos = w.resumed_position("cam/frame");
  REQUIRE(pos);
  CHECK(pos->instance == kInstance);
  const auto before = w.counters().at("cam/frame");
  MESSAGE("killed writer: " << before.stored << " stored, " << before.lost << " lost, " << before.overflow
                            << " overflow, position " << pos->next_seq);
  // The file accounts for exactly the sequence numbers below its position.
  CHECK(before.stored + before.lost + before.overflow == pos->next_seq - pos->attach_seq);
  // The stream went on to 2 * next while no recorder ran; then 20 more messages.
  const std::uint64_t resume_at = 2 * pos->next_seq;
  const int a = w.add_topic(decl("cam/frame"));
  w.note_lost(a, resume_at - pos->next_seq);
  for (std::uint64_t i = resume_at; i < resume_at + 20; ++i) {
    auto m = message(a, i, now_ns(), 1000);
    m.instance = kInstance;
    w.push(std::move(m));
  }
  w.note_published(a, resume_at + 20 - pos->attach_seq);
  w.finish();
  recording::RecordingReader r(path);
  CHECK(r.integrity_problem().empty());
  const auto s = r.summarize();
  CHECK(s.closed_cleanly);
  const auto& rc = *s.topics[0].recorder;
  CHECK(s.topics[0].messages == stored_before + 20);  // nothing stored before the kill was lost
  CHECK(rc.stored == stored_before + 20);
  REQUIRE(rc.published);
  CHECK(rc.stored + rc.lost + rc.overflow == *rc.published);
}
