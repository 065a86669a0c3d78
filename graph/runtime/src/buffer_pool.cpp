#include "fires/runtime/buffer_pool.hpp"

#include <algorithm>
#include <new>

namespace fires::runtime {
namespace {

// Each block starts with its capacity; the caller's bytes follow at 16-byte alignment (the
// camera frame's pixel vector is forced to 16).
constexpr std::size_t kHeader = 16;
constexpr std::align_val_t kAlign{16};

std::size_t& capacity_of(std::uint8_t* block) { return *reinterpret_cast<std::size_t*>(block - kHeader); }

std::uint8_t* new_block(std::size_t capacity) {
  auto* raw = static_cast<std::uint8_t*>(::operator new(capacity + kHeader, kAlign));
  auto* block = raw + kHeader;
  capacity_of(block) = capacity;
  return block;
}

void delete_block(std::uint8_t* block) { ::operator delete(block - kHeader, kAlign); }

class PoolAllocator final : public flatbuffers::Allocator {
 public:
  explicit PoolAllocator(std::shared_ptr<BufferPool> pool) : pool_(std::move(pool)) {}
  std::uint8_t* allocate(std::size_t size) override { return pool_->take(size); }
  void deallocate(std::uint8_t* p, std::size_t) override { pool_->give(p); }

 private:
  std::shared_ptr<BufferPool> pool_;
};

}  // namespace

std::shared_ptr<BufferPool> BufferPool::create(std::size_t keep) {
  return std::shared_ptr<BufferPool>(new BufferPool(keep));
}

BufferPool::~BufferPool() {
  for (auto* b : free_) delete_block(b);
}

std::uint8_t* BufferPool::take(std::size_t size) {
  {
    std::lock_guard lock(mutex_);
    auto best = free_.end();
    for (auto it = free_.begin(); it != free_.end(); ++it)
      if (capacity_of(*it) >= size && (best == free_.end() || capacity_of(*it) < capacity_of(*best))) best = it;
    ++in_use_;
    if (best != free_.end()) {
      auto* b = *best;
      free_.erase(best);
      ++reused_;
      return b;
    }
    ++allocated_;
  }
  try {
    return new_block(std::max<std::size_t>(size, 1));
  } catch (...) {
    std::lock_guard lock(mutex_);
    --in_use_;
    throw;
  }
}

void BufferPool::give(std::uint8_t* block) {
  if (!block) return;
  std::uint8_t* release = nullptr;
  {
    std::lock_guard lock(mutex_);
    --in_use_;
    if (free_.size() < keep_) {
      free_.push_back(block);
    } else {
      // Keep the biggest blocks: a stream whose messages grew reuses them.
      auto smallest = std::min_element(free_.begin(), free_.end(),
                                       [](auto* a, auto* b) { return capacity_of(a) < capacity_of(b); });
      if (smallest != free_.end() && capacity_of(*smallest) < capacity_of(block)) std::swap(*smallest, block);
      release = block;
    }
  }
  if (release) delete_block(release);
}

flatbuffers::Allocator* BufferPool::allocator(std::shared_ptr<BufferPool> pool) {
  return new PoolAllocator(std::move(pool));
}

std::size_t BufferPool::kept() const {
  std::lock_guard lock(mutex_);
  return free_.size();
}
std::size_t BufferPool::in_use() const {
  std::lock_guard lock(mutex_);
  return in_use_;
}
std::uint64_t BufferPool::reused() const {
  std::lock_guard lock(mutex_);
  return reused_;
}
std::uint64_t BufferPool::allocated() const {
  std::lock_guard lock(mutex_);
  return allocated_;
}

zmq::message_t message_from_builder(flatbuffers::FlatBufferBuilder& fbb) {
  auto* db = new flatbuffers::DetachedBuffer(fbb.Release());
  try {
    return zmq::message_t(
        db->data(), db->size(), [](void*, void* hint) { delete static_cast<flatbuffers::DetachedBuffer*>(hint); }, db);
  } catch (...) {
    delete db;
    throw;
  }
}

}  // namespace fires::runtime
