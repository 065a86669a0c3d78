// Recordings in SQLite, the writer: a queue, batched WAL transactions, background checkpoints.
// See recording.hpp; the schema is in sqlite_schema.hpp.
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "fires/recording/recording.hpp"
#include "fires/runtime/clock.hpp"
#include "sqlite_schema.hpp"

namespace fs = std::filesystem;

namespace fires::recording {
using namespace detail;
namespace {

constexpr int kPageSize = 65536;
// Inline catch-up (see AsyncRecordingWriter::commit): only when the WAL is big and the
// checkpointer is nearly done, so the extra stall is short and the next transaction can
// restart the WAL from its beginning.
constexpr std::int64_t kWalSoftFrames = 1024;  // 64 MiB
constexpr std::int64_t kWalCatchUpFrames = 256;

int wal_hook(void* self, sqlite3*, const char*, int frames) {
  static_cast<std::atomic<std::int64_t>*>(self)->store(frames);
  return SQLITE_OK;
}

}  // namespace

AsyncRecordingWriter::AsyncRecordingWriter(const std::string& path, const WriterOptions& opts)
    : path_(path), opts_(opts) {
  std::error_code ec;
  const bool reopen = opts.append && fs::exists(path, ec);
  if (reopen) {
    // Validates (SQLite, not truncated, the recording tables, the format) without writing, so a
    // file that is not a recording is refused untouched; a WAL left by a killed recorder is read.
    RecordingReader check(path);
    (void)check;
  } else if (fs::exists(path, ec)) {
    if (!opts.overwrite) throw RecordingError(Kind::Exists, path + " already exists (pass --overwrite to replace it)");
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix, ec);
  }
  const auto dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw RecordingError(Kind::Io, "cannot create " + path + ": the directory " + dir.string() + " does not exist");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr) !=
      SQLITE_OK) {
    const std::string msg = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecordingError(Kind::Io, "cannot create " + path + ": " + msg);
  }
  try {
    sqlite3_busy_timeout(db_, 10000);
    // Large pages: a 300 KB frame takes 5 overflow pages instead of 75 (3x faster inserts).
    exec(db_, "PRAGMA page_size=65536", path_);
    exec(db_, "PRAGMA journal_mode=WAL", path_);
    exec(db_, "PRAGMA synchronous=NORMAL", path_);
    exec(db_, "PRAGMA wal_autocheckpoint=0", path_);  // the checkpointer thread does it
    if (reopen) {
      load_existing();
    } else {
      exec(db_, "BEGIN", path_);
      exec(db_, kSchema, path_);
      exec(db_, ("INSERT INTO meta VALUES('format','" + std::to_string(kFormatVersion) + "'),('closed','0')").c_str(),
           path_);
      exec(db_, "COMMIT", path_);
    }
    // This run's segment: written with the first commit (a killed run still shows it).
    meta_dirty_["segments"] = std::to_string(segment_);
    meta_dirty_["segment." + std::to_string(segment_) + ".started_ns"] = std::to_string(runtime::now_ns());
    meta_dirty_["closed"] = "0";
    {
      // Check that WAL mode took (it cannot on some file systems).
      Stmt st{prepare(db_, "PRAGMA journal_mode", path_)};
      if (sqlite3_step(st) != SQLITE_ROW || column_text(st, 0) != "wal")
        throw RecordingError(Kind::Io, path_ + ": the file system does not support SQLite's WAL mode");
    }
    insert_ = prepare(db_,
                      "INSERT INTO messages(topic_id,seq,source_ns,publish_ns,receive_ns,envelope,payload) "
                      "VALUES(?,?,?,?,?,?,?)",
                      path_);
  } catch (...) {
    sqlite3_finalize(insert_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
  sqlite3_wal_hook(db_, wal_hook, &wal_frames_);
  writer_ = std::thread([this] { run(); });
  checkpoint_thread_ = std::thread([this] { checkpointer(); });
}

AsyncRecordingWriter::~AsyncRecordingWriter() {
  if (!finished_) {
    try {
      finish();
    } catch (...) {
    }
  }
}

void AsyncRecordingWriter::load_existing() {
  {
    Stmt st{prepare(db_, "SELECT id,name,type,schema_hash,schema,publisher,endpoint FROM topics ORDER BY id", path_,
                    Kind::Corrupt)};
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      // Topic ids are 1..n (the writer assigns them in order); anything else is not ours.
      if (sqlite3_column_int(st, 0) != static_cast<int>(topics_.size()) + 1)
        throw RecordingError(Kind::Corrupt, path_ + ": its topic ids are not 1.." + std::to_string(topics_.size() + 1) +
                                                " (not written by this recorder); refusing to append");
      TopicDecl d;
      d.name = column_text(st, 1);
      d.type = column_text(st, 2);
      d.schema_hash = static_cast<std::uint64_t>(sqlite3_column_int64(st, 3));
      d.schema = column_text(st, 4);
      d.publisher = column_text(st, 5);
      d.endpoint = column_text(st, 6);
      topics_.push_back(std::move(d));
    }
    if (rc != SQLITE_DONE)
      throw RecordingError(Kind::Corrupt, path_ + " is damaged (SQLite: " + sqlite_error(db_) + ")");
  }
  const std::size_t n = topics_.size();
  loaded_topics_ = n;
  applied_.assign(n, {});
  resumed_.assign(n, {});
  resumed_known_.assign(n, false);
  {
    Stmt st{prepare(db_, kSelectStats, path_, Kind::Corrupt)};
    while (sqlite3_step(st) == SQLITE_ROW) {
      const int id = sqlite3_column_int(st, 0);
      if (id < 1 || id > static_cast<int>(n)) continue;
      read_stats_row(st, applied_[static_cast<std::size_t>(id - 1)].counters);
    }
  }
  {
    // meta: segments, position/TOPIC = "instance(hex) attach_seq next_seq ended published_known".
    Stmt st{prepare(db_, "SELECT key,value FROM meta", path_, Kind::Corrupt)};
    while (sqlite3_step(st) == SQLITE_ROW) {
      const std::string key = column_text(st, 0), value = column_text(st, 1);
      if (key == "segments") segment_ = std::max(1, std::atoi(value.c_str())) + 1;
      if (!key.starts_with("position/")) continue;
      const std::string name = key.substr(9);
      for (std::size_t i = 0; i < n; ++i) {
        if (topics_[i].name != name) continue;
        char inst[32] = {};
        unsigned long long attach = 0, next = 0;
        int ended = 0, known = 1;
        if (std::sscanf(value.c_str(), "%31s %llu %llu %d %d", inst, &attach, &next, &ended, &known) != 5) break;
        StreamPosition p;
        p.instance = std::strtoull(inst, nullptr, 16);
        p.attach_seq = attach;
        p.next_seq = next;
        p.ended = ended != 0;
        applied_[i].position = p;
        applied_[i].published_known = known != 0;
        resumed_[i] = p;
        resumed_known_[i] = p.instance != 0;
      }
    }
  }
  // The previous run was counted as segment 1 when the file had no segments key yet.
  counters_.clear();
  for (const auto& a : applied_) counters_.push_back(a.counters);
  published_known_.clear();
  for (const auto& a : applied_) published_known_.push_back(a.published_known);
  pending_.assign(n, {});
  tx_stored_.assign(n, 0);
  tx_bytes_.assign(n, 0);
  progress_ = {};
}

std::optional<StreamPosition> AsyncRecordingWriter::resumed_position(const std::string& topic) const {
  std::lock_guard lk(mu_);
  for (std::size_t i = 0; i < loaded_topics_ && i < topics_.size(); ++i)
    if (topics_[i].name == topic && resumed_known_[i]) return resumed_[i];
  return std::nullopt;
}

void AsyncRecordingWriter::set_meta(const std::string& key, const std::string& value) {
  std::lock_guard lk(mu_);
  meta_dirty_[key] = value;
}

int AsyncRecordingWriter::add_topic(const TopicDecl& t) {
  std::lock_guard lk(mu_);
  for (std::size_t i = 0; i < loaded_topics_; ++i)
    if (topics_[i].name == t.name) {
      topics_[i] = t;
      topic_dirty_.push_back(static_cast<int>(i + 1));
      return static_cast<int>(i + 1);
    }
  topics_.push_back(t);
  pending_.emplace_back();
  resumed_.emplace_back();
  resumed_known_.push_back(false);
  applied_.emplace_back();  // like every Applied, accessed under mu_ only
  counters_.emplace_back();
  published_known_.push_back(true);
  const int id = static_cast<int>(topics_.size());
  topic_dirty_.push_back(id);
  counters_dirty_ = true;
  return id;
}

void AsyncRecordingWriter::update_topic(int topic, const TopicDecl& t) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(topics_.size())) return;
  topics_[static_cast<std::size_t>(topic - 1)] = t;
  topic_dirty_.push_back(topic);
}

bool AsyncRecordingWriter::push(PendingMessage&& m) {
  const std::size_t size = m.payload.size() + m.envelope.size();
  {
    std::lock_guard lk(mu_);
    if (m.topic < 1 || m.topic > static_cast<int>(counters_.size())) return false;
    const auto i = static_cast<std::size_t>(m.topic - 1);
    auto& c = counters_[i];
    // One message larger than the whole queue still gets in when the queue is empty.
    if (failed_ || finishing_ || (queued_bytes_ + size > opts_.max_queue_bytes && queued_bytes_ > 0)) {
      ++c.overflow;
      ++progress_.overflow;
      counters_dirty_ = true;
      // In the file after what is queued before it, with the position past it.
      ++pending_[i].overflow;
      if (m.instance) pending_[i].position = StreamPosition{m.instance, m.attach_seq, m.seq + 1, false};
      return false;
    }
    queued_bytes_ += size;
    progress_.max_queued_bytes = std::max(progress_.max_queued_bytes, queued_bytes_);
    Queued q{std::move(m), pending_[i]};
    pending_[i] = {};
    queue_.push_back(std::move(q));
  }
  cv_.notify_one();
  return true;
}

void AsyncRecordingWriter::note_lost(int topic, std::uint64_t n) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size()) || n == 0) return;
  counters_[static_cast<std::size_t>(topic - 1)].lost += n;
  pending_[static_cast<std::size_t>(topic - 1)].lost += n;
  progress_.lost += n;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_rejected(int topic, std::uint64_t n) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  counters_[static_cast<std::size_t>(topic - 1)].rejected += n;
  pending_[static_cast<std::size_t>(topic - 1)].rejected += n;
  progress_.rejected += n;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_published(int topic, std::uint64_t n) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  const auto i = static_cast<std::size_t>(topic - 1);
  if (published_known_[i]) counters_[i].published = counters_[i].published.value_or(0) + n;
  pending_[i].published = pending_[i].published.value_or(0) + n;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_published_unknown(int topic) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  const auto i = static_cast<std::size_t>(topic - 1);
  published_known_[i] = false;
  counters_[i].published.reset();
  pending_[i].published_unknown = true;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::note_position(int topic, const StreamPosition& p) {
  std::lock_guard lk(mu_);
  if (topic < 1 || topic > static_cast<int>(counters_.size())) return;
  pending_[static_cast<std::size_t>(topic - 1)].position = p;
  counters_dirty_ = true;
}

void AsyncRecordingWriter::apply(std::size_t i, const Pending& p) {
  if (p.empty()) return;
  auto& a = applied_[i];
  a.counters.lost += p.lost;
  a.counters.overflow += p.overflow;
  a.counters.rejected += p.rejected;
  if (p.published_unknown) {
    a.published_known = false;
    a.counters.published.reset();
  }
  if (p.published && a.published_known) a.counters.published = a.counters.published.value_or(0) + *p.published;
  if (p.position) a.position = *p.position;
  applied_dirty_ = true;
}

std::string AsyncRecordingWriter::error() const {
  std::lock_guard lk(mu_);
  return error_;
}

WriterProgress AsyncRecordingWriter::progress() const {
  std::lock_guard lk(mu_);
  auto p = progress_;
  p.queued = queue_.size();
  p.queued_bytes = queued_bytes_;
  p.wal_backlog_pages = std::max<std::int64_t>(0, wal_frames_.load() - backfilled_.load());
  return p;
}

std::map<std::string, TopicCounters> AsyncRecordingWriter::counters() const {
  std::lock_guard lk(mu_);
  std::map<std::string, TopicCounters> out;
  for (std::size_t i = 0; i < topics_.size(); ++i) out[topics_[i].name] = counters_[i];
  return out;
}

void AsyncRecordingWriter::fail(const std::string& sentence) {
  if (in_tx_) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    in_tx_ = false;
  }
  std::lock_guard lk(mu_);
  if (error_.empty()) error_ = sentence;
  failed_ = true;
  // What the rolled-back batch held is not in the file: count it as dropped by the recorder.
  for (std::size_t i = 0; i < tx_stored_.size(); ++i) {
    counters_[i].stored -= tx_stored_[i];
    counters_[i].stored_bytes -= tx_bytes_[i];
    counters_[i].overflow += tx_stored_[i];
    progress_.stored -= tx_stored_[i];
    progress_.stored_bytes -= tx_bytes_[i];
    progress_.overflow += tx_stored_[i];
    tx_stored_[i] = tx_bytes_[i] = 0;
  }
}

void AsyncRecordingWriter::commit(bool final) {
  // Snapshot what the producer changed since the last commit.
  std::vector<std::pair<int, TopicDecl>> topics;
  std::vector<std::pair<int, TopicCounters>> counts;
  std::map<std::string, std::string> meta;
  {
    std::lock_guard lk(mu_);
    for (int id : topic_dirty_) topics.emplace_back(id, topics_[static_cast<std::size_t>(id - 1)]);
    topic_dirty_.clear();
    meta.swap(meta_dirty_);
    // The file's view (applied in stream order), not the live counters: see the file comment.
    if (applied_dirty_ || in_tx_ || final)
      for (std::size_t i = 0; i < applied_.size(); ++i) {
        counts.emplace_back(static_cast<int>(i + 1), applied_[i].counters);
        const auto& p = applied_[i].position;
        if (p.instance)
          meta["position/" + topics_[i].name] = fmt::format("{:016x} {} {} {} {}", p.instance, p.attach_seq, p.next_seq,
                                                            p.ended ? 1 : 0, applied_[i].published_known ? 1 : 0);
      }
    applied_dirty_ = false;
    counters_dirty_ = false;
  }
  if (final) {
    meta["closed"] = std::string("1");  // a string, not a literal: GCC 12 -Wrestrict false positive
    meta["closed_ns"] = std::to_string(runtime::now_ns());
  }
  if (!in_tx_ && topics.empty() && counts.empty() && meta.empty()) return;
  if (!in_tx_) {
    exec(db_, "BEGIN", path_);
    in_tx_ = true;
  }
  if (!topics.empty()) {
    Stmt st{prepare(
        db_, "INSERT OR REPLACE INTO topics(id,name,type,schema_hash,schema,publisher,endpoint) VALUES(?,?,?,?,?,?,?)",
        path_)};
    for (const auto& [id, t] : topics) {
      sqlite3_bind_int(st, 1, id);
      sqlite3_bind_text(st, 2, t.name.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 3, t.type.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(st, 4, static_cast<sqlite3_int64>(t.schema_hash));
      sqlite3_bind_text(st, 5, t.schema.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 6, t.publisher.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 7, t.endpoint.c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(st) != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
      sqlite3_reset(st);
    }
  }
  if (!counts.empty()) {
    Stmt st{prepare(
        db_,
        "INSERT OR REPLACE INTO stats(topic_id,stored,stored_bytes,lost,overflow,rejected,published,updated_ns) "
        "VALUES(?,?,?,?,?,?,?,?)",
        path_)};
    const auto now = runtime::now_ns();
    for (const auto& [id, c] : counts) {
      sqlite3_bind_int(st, 1, id);
      sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(c.stored));
      sqlite3_bind_int64(st, 3, static_cast<sqlite3_int64>(c.stored_bytes));
      sqlite3_bind_int64(st, 4, static_cast<sqlite3_int64>(c.lost));
      sqlite3_bind_int64(st, 5, static_cast<sqlite3_int64>(c.overflow));
      sqlite3_bind_int64(st, 6, static_cast<sqlite3_int64>(c.rejected));
      if (c.published)
        sqlite3_bind_int64(st, 7, static_cast<sqlite3_int64>(*c.published));
      else
        sqlite3_bind_null(st, 7);
      sqlite3_bind_int64(st, 8, now);
      if (sqlite3_step(st) != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
      sqlite3_reset(st);
    }
  }
  if (!meta.empty()) {
    Stmt st{prepare(db_, "INSERT OR REPLACE INTO meta(key,value) VALUES(?,?)", path_)};
    for (const auto& [k, v] : meta) {
      sqlite3_bind_text(st, 1, k.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(st, 2, v.c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(st) != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
      sqlite3_reset(st);
    }
  }
  const auto t0 = runtime::now_ns();
  exec(db_, "COMMIT", path_);
  in_tx_ = false;
  {
    std::lock_guard lk(mu_);
    std::fill(tx_stored_.begin(), tx_stored_.end(), 0);
    std::fill(tx_bytes_.begin(), tx_bytes_.end(), 0);
  }
  // A WAL that grew large is restarted from its start by the next transaction only once every
  // frame has been checkpointed; when the checkpointer is nearly there, finish the job here
  // (a short stall) rather than letting the WAL grow without bound.
  const auto frames = wal_frames_.load();
  if (!final && frames > kWalSoftFrames && frames - backfilled_.load() < kWalCatchUpFrames) {
    int log = 0, done = 0;
    if (sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &done) == SQLITE_OK && log == done)
      backfilled_ = done;
  }
  std::lock_guard lk(mu_);
  ++progress_.commits;
  progress_.max_commit_s = std::max(progress_.max_commit_s, runtime::ns_to_s(runtime::now_ns() - t0));
}

void AsyncRecordingWriter::run() {
  const auto interval = runtime::s_to_ns(opts_.commit_interval_s);
  std::int64_t tx_start = 0;
  std::deque<Queued> batch;
  std::vector<Pending> after_batch;  // accounting noted after the batch's messages
  auto count_as_overflow = [&] {
    std::lock_guard lk(mu_);
    for (const auto& q : batch) {
      ++counters_[static_cast<std::size_t>(q.m.topic - 1)].overflow;
      ++progress_.overflow;
      queued_bytes_ -= q.m.payload.size() + q.m.envelope.size();
    }
    batch.clear();
    after_batch.clear();
  };
  for (;;) {
    bool finishing = false;
    {
      std::unique_lock lk(mu_);
      if (in_tx_) {
        // A batch is open: commit it by its deadline even when nothing else arrives.
        const auto left = std::max<std::int64_t>(0, tx_start + interval - runtime::now_ns());
        cv_.wait_for(lk, std::chrono::nanoseconds(left), [&] { return !queue_.empty() || finishing_; });
      } else {
        // Idle: bookkeeping-only changes (drop counts...) are committed within a few intervals.
        cv_.wait_for(lk, std::chrono::nanoseconds(4 * interval), [&] { return !queue_.empty() || finishing_; });
      }
      batch.swap(queue_);
      after_batch.swap(pending_);
      pending_.assign(topics_.size(), {});
      finishing = finishing_;
    }
    if (failed_) {
      count_as_overflow();
      if (finishing) return;
      continue;
    }
    try {
      while (!batch.empty()) {
        if (!in_tx_) {
          exec(db_, "BEGIN", path_);
          in_tx_ = true;
          tx_start = runtime::now_ns();
        }
        auto& m = batch.front().m;
        sqlite3_bind_int(insert_, 1, m.topic);
        sqlite3_bind_int64(insert_, 2, static_cast<sqlite3_int64>(m.seq));
        sqlite3_bind_int64(insert_, 3, m.source_ns);
        sqlite3_bind_int64(insert_, 4, m.publish_ns);
        sqlite3_bind_int64(insert_, 5, m.receive_ns);
        sqlite3_bind_blob(insert_, 6, m.envelope.data(), static_cast<int>(m.envelope.size()), SQLITE_STATIC);
        sqlite3_bind_blob(insert_, 7, m.payload.data(), static_cast<int>(m.payload.size()), SQLITE_STATIC);
        const int rc = sqlite3_step(insert_);
        sqlite3_reset(insert_);
        sqlite3_clear_bindings(insert_);
        if (rc != SQLITE_DONE) throw RecordingError(Kind::Io, path_ + ": " + sqlite_error(db_));
        {
          std::lock_guard lk(mu_);
          const auto i = static_cast<std::size_t>(m.topic - 1);
          ++counters_[i].stored;
          counters_[i].stored_bytes += m.payload.size();
          apply(i, batch.front().before);
          ++applied_[i].counters.stored;
          applied_[i].counters.stored_bytes += m.payload.size();
          if (m.instance) applied_[i].position = StreamPosition{m.instance, m.attach_seq, m.seq + 1, false};
          applied_dirty_ = true;
          if (tx_stored_.size() <= i) tx_stored_.resize(i + 1), tx_bytes_.resize(i + 1);
          ++tx_stored_[i];
          tx_bytes_[i] += m.payload.size();
          ++progress_.stored;
          progress_.stored_bytes += m.payload.size();
          queued_bytes_ -= m.payload.size() + m.envelope.size();
        }
        batch.pop_front();
        if (runtime::now_ns() - tx_start >= interval) commit(false);
      }
      {
        std::lock_guard lk(mu_);
        for (std::size_t i = 0; i < after_batch.size(); ++i) apply(i, after_batch[i]);
        after_batch.clear();
      }
      if (!in_tx_ || runtime::now_ns() - tx_start >= interval) commit(false);
      if (finishing) {
        std::lock_guard lk(mu_);
        if (!queue_.empty()) continue;
      }
      if (finishing) {
        commit(true);
        return;
      }
    } catch (const std::exception& e) {
      fail(e.what());
      count_as_overflow();
      if (finishing) return;
    }
  }
}

void AsyncRecordingWriter::checkpointer() {
  sqlite3* c = nullptr;
  if (sqlite3_open_v2(path_.c_str(), &c, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    sqlite3_close(c);
    return;  // checkpoints then happen at finish(); the recording itself is unaffected
  }
  sqlite3_busy_timeout(c, 100);
  // A connection learns that the file is in WAL mode on its first read.
  sqlite3_exec(c, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
  while (!stop_checkpointer_) {
    int log = 0, done = 0;
    if (wal_frames_.load() > 0 &&
        sqlite3_wal_checkpoint_v2(c, nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &done) == SQLITE_OK && done >= 0)
      backfilled_ = done;
    ::usleep(10'000);
  }
  sqlite3_close(c);
}

void AsyncRecordingWriter::finish() {
  if (finished_) return;
  finished_ = true;
  {
    std::lock_guard lk(mu_);
    finishing_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
  stop_checkpointer_ = true;
  if (checkpoint_thread_.joinable()) checkpoint_thread_.join();
  sqlite3_finalize(insert_);
  insert_ = nullptr;
  if (!failed_) {
    // Fold the WAL into the database so the file is complete on its own.
    if (sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr) != SQLITE_OK)
      fail(path_ + ": final checkpoint failed: " + sqlite_error(db_));
    // Back to a rollback journal: a finished recording in WAL mode makes every later read-only
    // open (fires info, replay, RecordingReader) create FILE-shm and FILE-wal beside it, which a
    // read-only connection cannot remove again. Leaving WAL mode deletes the WAL file too.
    else if (sqlite3_exec(db_, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr) != SQLITE_OK)
      fail(path_ + ": leaving WAL mode failed: " + sqlite_error(db_));
  }
  if (sqlite3_close(db_) != SQLITE_OK && !failed_) fail(path_ + ": close failed: " + sqlite_error(db_));
  db_ = nullptr;
  if (failed_) throw RecordingError(Kind::Io, error());
}

}  // namespace fires::recording
