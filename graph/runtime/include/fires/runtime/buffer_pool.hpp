// fires/runtime/buffer_pool.hpp — large message buffers recycled between a publisher and ZeroMQ.
//
// A large payload (a 307 KB camera frame) is built in a FlatBufferBuilder and handed to ZeroMQ
// without a copy (message_from_builder); ZeroMQ's I/O thread frees the buffer once it is
// written to the socket. Built each time in a fresh allocation, every frame would pay for its
// pages again (the allocator returns such large blocks to the system, so each new one page-faults
// on first touch). A BufferPool keeps a few freed blocks and hands them out again: the builder
// writes into memory that is already mapped. The pool is shared: every block's allocator holds
// it, so blocks still queued in ZeroMQ when their publisher is gone return to a live pool.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <flatbuffers/flatbuffers.h>
#include <zmq.hpp>

namespace fires::runtime {

class BufferPool {
 public:
  /// keep: freed blocks kept for reuse; blocks given back beyond that are released.
  static std::shared_ptr<BufferPool> create(std::size_t keep = 4);
  ~BufferPool();
  BufferPool(const BufferPool&) = delete;
  BufferPool& operator=(const BufferPool&) = delete;

  /// A block of at least `size` bytes, 16-byte aligned: the smallest kept block that is big
  /// enough, else a new one. Thread-safe.
  std::uint8_t* take(std::size_t size);
  /// Returns a block from take() of this pool (from any thread).
  void give(std::uint8_t* block);

  /// A FlatBufferBuilder allocator that takes and gives blocks of `pool`. Pass it with
  /// own_allocator = true: the builder, and the DetachedBuffer it releases, delete it.
  static flatbuffers::Allocator* allocator(std::shared_ptr<BufferPool> pool);

  /// Counters over the pool's life (tests, diagnostics).
  std::size_t kept() const;
  std::size_t in_use() const;
  std::uint64_t reused() const;
  std::uint64_t allocated() const;

 private:
  explicit BufferPool(std::size_t keep) : keep_(keep) {}
  mutable std::mutex mutex_;
  std::size_t keep_;
  std::vector<std::uint8_t*> free_;
  std::size_t in_use_ = 0;
  std::uint64_t reused_ = 0, allocated_ = 0;
};

/// Moves the finished buffer of `fbb` into a ZeroMQ message without copying; ZeroMQ frees it
/// (through the builder's allocator, e.g. back to its BufferPool) once it is sent or dropped.
/// `fbb` is left without a buffer (reusable: it allocates again on first use).
zmq::message_t message_from_builder(flatbuffers::FlatBufferBuilder& fbb);

}  // namespace fires::runtime
