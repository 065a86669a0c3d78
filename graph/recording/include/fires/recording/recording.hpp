// fires/recording/recording.hpp — recordings of topics in one SQLite file (`fires record`, `fires
// info`, `fires replay`). Storage only: no ZeroMQ here, so it is tested on its own.
//
// A recording is self-describing: the `topics` table holds each topic's type, schema hash and
// schema text (.fbs), the `messages` table one row per message with its envelope and payload,
// the `stats` table the recorder's accounting per topic (stored / lost before the recorder /
// dropped by the recorder / rejected / published), and `meta` key-value facts (format, graph,
// namespace, start, whether the recorder closed it cleanly).
//
//   CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
//   CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, type TEXT NOT NULL,
//                       schema_hash INTEGER NOT NULL, schema TEXT NOT NULL,
//                       publisher TEXT NOT NULL, endpoint TEXT NOT NULL);
//   CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, seq INTEGER NOT NULL,
//                         source_ns INTEGER NOT NULL, publish_ns INTEGER NOT NULL,
//                         receive_ns INTEGER NOT NULL, envelope BLOB NOT NULL, payload BLOB NOT NULL);
//   CREATE INDEX messages_topic_time ON messages(topic_id, publish_ns);
//   CREATE TABLE stats(topic_id INTEGER PRIMARY KEY, stored, stored_bytes, lost, overflow,
//                      rejected, published, updated_ns);
//
// Durability: WAL mode, synchronous=NORMAL; the writer commits at least every
// `commit_interval_s` (25 ms: a quarter of the 100 ms loss budget, the rest is slack for a
// loaded machine), so a recorder killed with SIGKILL leaves a readable file that misses at most
// the last commit interval plus what was still queued. Checkpoints (the copy
// from the WAL into the database, with its fsync) run on a separate connection and thread, so a
// slow disk never stalls a commit. The stats rows are written in the same transaction as the
// messages they count, so they always agree with the file.
//
// Every message handed to the writer is either stored or counted (`overflow` when the queue is
// full); `lost` counts sequence gaps the receiver saw. Invariant of a cleanly ended topic:
// stored + lost + overflow == published (rejected buffers also appear in `lost`, as the gap they
// left in the sequence numbers).
//
// Going on in the same file (WriterOptions::append, what a restarted `fires launch --record`
// recorder does): the topics and their counters are loaded and continue; `meta` counts the
// recorder runs (`segments`, `segment.N.started_ns`). So that the next recorder can count the
// messages it missed while no recorder ran, each topic's stream position — the publisher
// instance, the sequence number the recorder attached at and the next one it has not accounted
// for — is committed with the counters (meta `position/TOPIC`). The counters and positions the
// file holds are applied in stream order (a drop is counted in the file only after the messages
// queued before it are stored), so a recorder killed at any instant leaves a file whose stats
// account for exactly the sequence numbers below each position.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace fires::recording {

inline constexpr int kFormatVersion = 1;

/// A recording could not be opened, read or written. what() is one sentence naming the file.
class RecordingError : public std::runtime_error {
 public:
  enum class Kind {
    NotFound,      // no such file
    NotSqlite,     // not an SQLite database
    NotRecording,  // an SQLite database without the recording tables
    Truncated,     // shorter than its header says
    Corrupt,       // SQLite reports damage
    Exists,        // refusing to overwrite
    Io,            // cannot create / write (disk full, permissions)
  };
  RecordingError(Kind k, const std::string& what) : std::runtime_error(what), kind(k) {}
  Kind kind;
  /// CLI exit code: 2 for bad input (the file), 1 for failures while writing.
  int exit_code() const { return kind == Kind::Io ? 1 : 2; }
};

struct TopicDecl {
  /// "node/output".
  std::string name;
  /// Fully qualified message type.
  std::string type;
  std::uint64_t schema_hash = 0;
  /// .fbs text of the type's family and its includes (fires::msgs::schema_text).
  std::string schema;
  /// Node id that published it (from the greeting), "" when unknown.
  std::string publisher;
  std::string endpoint;
};

/// Recorder accounting of one topic (see the file comment for the invariant).
struct TopicCounters {
  std::uint64_t stored = 0;
  std::uint64_t stored_bytes = 0;
  /// Sequence gaps: published but never reached the recorder.
  std::uint64_t lost = 0;
  /// Reached the recorder but its queue was full.
  std::uint64_t overflow = 0;
  /// Failed verification (corrupt, truncated, wrong type).
  std::uint64_t rejected = 0;
  /// Messages the publisher sent while the recorder was attached, known from its end of
  /// stream; nullopt while the stream is open or after an unclean publisher restart.
  std::optional<std::uint64_t> published;
  std::uint64_t dropped() const { return lost + overflow; }
};

/// Where a recorder stands in one topic's stream (see the file comment).
struct StreamPosition {
  /// Publisher instance (TopicPublisher's random id); 0 = none yet.
  std::uint64_t instance = 0;
  /// First sequence number of this instance the recorder accounts for (published counts from it).
  std::uint64_t attach_seq = 0;
  /// Every sequence number below this is stored or counted.
  std::uint64_t next_seq = 0;
  /// The instance's end of stream was accounted for.
  bool ended = false;
  bool operator==(const StreamPosition&) const = default;
};

/// One message as handed to the writer. The bytes must stay valid until the writer is done
/// with it, which `owner` guarantees (e.g. the transport's frames).
struct PendingMessage {
  int topic = 0;  // id from AsyncRecordingWriter::add_topic
  std::uint64_t seq = 0;
  std::int64_t source_ns = 0;
  std::int64_t publish_ns = 0;
  std::int64_t receive_ns = 0;
  std::span<const std::uint8_t> envelope;
  std::span<const std::uint8_t> payload;
  std::shared_ptr<const void> owner;
  /// Its stream: publisher instance and the recorder's attach point (for the stream position).
  std::uint64_t instance = 0;
  std::uint64_t attach_seq = 0;
};

struct WriterOptions {
  /// Upper bound between commits while messages arrive, seconds.
  double commit_interval_s = 0.025;
  /// Bytes the queue may hold before new messages are dropped (and counted).
  std::size_t max_queue_bytes = std::size_t{512} << 20;
  /// Replace an existing file (and its -wal/-shm) instead of refusing.
  bool overwrite = false;
  /// Go on in an existing recording (a new segment; counters continue); create it when absent.
  /// Refuses (NotRecording, NotSqlite...) a file that is not a recording, and never changes it then.
  bool append = false;
};

/// Progress snapshot of a writer (thread-safe copy).
struct WriterProgress {
  std::uint64_t stored = 0, stored_bytes = 0, overflow = 0, lost = 0, rejected = 0;
  std::size_t queued = 0, queued_bytes = 0, max_queued_bytes = 0;
  std::uint64_t commits = 0;
  double max_commit_s = 0;
  /// WAL frames (64 KiB pages) not yet copied into the database by the checkpointer.
  std::int64_t wal_backlog_pages = 0;
};

/// Writes a recording from a background thread: bounded queue, batched transactions committed
/// at least every commit_interval_s, checkpoints on a second thread. Thread-safe: one producer
/// thread (the receiver) calls add_topic/push/note_*; finish() from any thread once.
class AsyncRecordingWriter {
 public:
  /// Creates the file with the schema, or reopens it (opts.append). Throws RecordingError (Exists,
  /// Io; with append also NotSqlite, NotRecording, Corrupt).
  AsyncRecordingWriter(const std::string& path, const WriterOptions& opts = {});
  /// Finishes if finish() was not called (errors are swallowed then).
  ~AsyncRecordingWriter();
  AsyncRecordingWriter(const AsyncRecordingWriter&) = delete;
  AsyncRecordingWriter& operator=(const AsyncRecordingWriter&) = delete;

  /// A meta key; written with the next commit.
  void set_meta(const std::string& key, const std::string& value);
  /// Declares a topic; returns its id. Written before any message that refers to it. A topic of
  /// the same name loaded from an appended file keeps its id and counters (its declaration is updated).
  int add_topic(const TopicDecl& t);
  /// Appended file: the topic's stream position as the previous recorder left it; nullopt for a
  /// new file or topic.
  std::optional<StreamPosition> resumed_position(const std::string& topic) const;
  /// Recorder run in this file: 1 for a new file, previous runs + 1 when appending.
  int segment() const { return segment_; }
  /// The topic's stream is now at `p` (an end of stream, or the attach point of a new instance);
  /// committed in order with the messages.
  void note_position(int topic, const StreamPosition& p);
  /// Updates the publisher / type of a declared topic (e.g. once its greeting arrived).
  void update_topic(int topic, const TopicDecl& t);
  /// Queues a message. Returns false (and counts it as overflow) when the queue is full or the
  /// writer has failed.
  bool push(PendingMessage&& m);
  void note_lost(int topic, std::uint64_t n);
  void note_rejected(int topic, std::uint64_t n = 1);
  /// The publisher ended cleanly after sending `n` messages since the recorder attached.
  void note_published(int topic, std::uint64_t n);
  /// The publisher restarted without ending: the published count is unknown from now on.
  void note_published_unknown(int topic);

  /// Drains the queue, commits, marks the file closed cleanly, checkpoints and closes.
  /// Throws RecordingError when the writer failed at any point (the file then holds what was
  /// committed before the failure).
  void finish();

  /// Set when the writer thread failed (e.g. disk full); then every push is counted as overflow.
  bool failed() const { return failed_.load(); }
  std::string error() const;
  WriterProgress progress() const;
  std::map<std::string, TopicCounters> counters() const;
  const std::string& path() const { return path_; }

 private:
  void run();
  void checkpointer();
  /// Writes dirty topics, meta and stats rows, then COMMIT. Writer thread only.
  void commit(bool final);
  /// Rolls back the open batch (counting it as overflow) and marks the writer failed.
  void fail(const std::string& sentence);
  /// Loads topics, counters and positions of an existing recording (append). Constructor only.
  void load_existing();

  /// Accounting not yet applied to the file's view, in stream order (see the file comment).
  struct Pending {
    std::uint64_t lost = 0, overflow = 0, rejected = 0;
    std::optional<std::uint64_t> published;  // an end of stream: messages since the attach point
    bool published_unknown = false;
    std::optional<StreamPosition> position;
    bool empty() const { return !lost && !overflow && !rejected && !published && !published_unknown && !position; }
  };
  /// What the file says of a topic: its counters and position as of the messages stored so far.
  struct Applied {
    TopicCounters counters;
    bool published_known = true;
    StreamPosition position;
  };
  void apply(std::size_t topic, const Pending& p);  // writer thread

  std::string path_;
  WriterOptions opts_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  bool in_tx_ = false;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  struct Queued {
    PendingMessage m;
    Pending before;  // accounting noted before this message was queued
  };
  std::deque<Queued> queue_;
  std::vector<Pending> pending_;         // by id - 1: noted after the last queued message of the topic
  std::vector<Applied> applied_;         // by id - 1; writer thread (and the constructor)
  std::vector<StreamPosition> resumed_;  // by id - 1: as loaded (append)
  std::vector<bool> resumed_known_;      // by id - 1: resumed_ holds a loaded position
  bool applied_dirty_ = false;
  int segment_ = 1;
  std::size_t loaded_topics_ = 0;
  std::size_t queued_bytes_ = 0;                     // queue plus the batch the writer is inserting
  std::vector<TopicDecl> topics_;                    // by id - 1
  std::vector<TopicCounters> counters_;              // by id - 1; stored/stored_bytes kept by the writer
  std::vector<bool> published_known_;                // false after an unclean publisher restart
  std::vector<std::uint64_t> tx_stored_, tx_bytes_;  // in the open transaction, by id - 1
  std::vector<int> topic_dirty_;
  std::map<std::string, std::string> meta_dirty_;
  bool counters_dirty_ = false;
  bool finishing_ = false;
  WriterProgress progress_;
  std::atomic<bool> failed_{false};
  std::string error_;

  std::atomic<bool> stop_checkpointer_{false};
  std::atomic<std::int64_t> wal_frames_{0};
  std::atomic<std::int64_t> backfilled_{0};
  std::thread writer_, checkpoint_thread_;
  bool finished_ = false;
};

// ---- reading ----------------------------------------------------------------------------

struct TopicRow {
  int id = 0;
  TopicDecl decl;
};

/// Per-topic facts computed from the messages (and the recorder's stats row when present).
struct TopicSummary {
  TopicRow topic;
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::int64_t first_publish_ns = 0, last_publish_ns = 0;
  std::int64_t first_receive_ns = 0, last_receive_ns = 0;
  std::uint64_t first_seq = 0, last_seq = 0;
  /// Runs of missing sequence numbers between stored messages, and how many are missing.
  std::uint64_t gaps = 0, missing = 0;
  /// Sequence numbers that went backwards (a publisher restart).
  std::uint64_t restarts = 0;
  std::optional<TopicCounters> recorder;
  double rate_hz() const;
};

struct RecordingSummary {
  std::string path;
  std::uint64_t file_bytes = 0;
  std::map<std::string, std::string> meta;
  std::vector<TopicSummary> topics;
  std::int64_t start_ns = 0, end_ns = 0;  // first / last publish over all topics
  std::uint64_t messages = 0, bytes = 0;
  /// The recorder finished the file (meta closed = 1); false after a crash or kill.
  bool closed_cleanly = false;
  double duration_s() const;
};

/// One message read back; the spans are valid until the cursor advances.
struct MessageView {
  int topic = 0;
  std::uint64_t seq = 0;
  std::int64_t source_ns = 0, publish_ns = 0, receive_ns = 0;
  std::span<const std::uint8_t> envelope;
  std::span<const std::uint8_t> payload;
};

/// Read-only access to a recording (also while a recorder is still writing it).
class RecordingReader {
 public:
  /// Opens and validates: the file exists, is SQLite, is not shorter than its header says and
  /// has the recording tables. Throws RecordingError with one sentence otherwise.
  explicit RecordingReader(const std::string& path);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<TopicRow>& topics() const { return topics_; }
  const TopicRow* find_topic(const std::string& name) const;
  std::map<std::string, std::string> meta() const;
  /// Scans the message metadata (not the payloads). Throws RecordingError(Corrupt).
  RecordingSummary summarize() const;
  /// First and last publish_ns over the given topics (index lookups); nullopt when they hold
  /// no message.
  std::optional<std::pair<std::int64_t, std::int64_t>> time_range(const std::vector<int>& topic_ids) const;
  /// Messages of the topics with from_ns <= publish_ns <= to_ns (index scan).
  std::uint64_t count(const std::vector<int>& topic_ids, std::int64_t from_ns, std::int64_t to_ns) const;
  /// Full SQLite integrity check; returns "" when fine, else the first problem.
  std::string integrity_problem() const;

  /// Messages of the given topics with from_ns <= publish_ns <= to_ns, in publish order
  /// (a merge of per-topic index scans, so nothing is sorted in memory).
  class Cursor {
   public:
    ~Cursor();
    Cursor(Cursor&&) noexcept;
    Cursor& operator=(Cursor&&) noexcept;
    /// Advances; false at the end. Throws RecordingError(Corrupt) on damage.
    bool next(MessageView& out);

   private:
    friend class RecordingReader;
    Cursor() = default;
    struct Head {
      sqlite3_stmt* stmt = nullptr;
      int topic = 0;
      bool has_row = false;
    };
    void step(Head& h);
    std::string path_;
    sqlite3* db_ = nullptr;
    std::vector<Head> heads_;
    int current_ = -1;
  };
  Cursor read(const std::vector<int>& topic_ids, std::int64_t from_ns, std::int64_t to_ns) const;

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<TopicRow> topics_;
};

}  // namespace fires::recording
