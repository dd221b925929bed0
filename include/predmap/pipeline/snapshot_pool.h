#pragma once
/// \file snapshot_pool.h
/// \brief SnapshotPool<T>: reusable storage for immutable snapshots handed out as
/// std::shared_ptr<const T>, without a heap allocation per snapshot.
#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <vector>

namespace predmap {

/// A pool of T slots for a single writer and any number of readers.
///
/// The writer takes a slot that no reader holds (acquire()), fills it, and publishes it
/// (publish()) as a shared_ptr<const T>; readers copy that pointer freely. The shared_ptr's
/// control block lives in the slot (a one-block allocator), and its deallocation, the last
/// thing the last owner does, marks the slot free with a release store that acquire()
/// reads with acquire: the writer never touches a slot a reader may still be reading, and
/// a cycle allocates nothing once the pool holds enough slots (usually 2 or 3: the
/// published one, the one being built, one a slow reader still holds). A new slot is
/// allocated only when every slot is held. Snapshots outlive the pool: a slot still held
/// when the pool is destroyed is freed by its last owner.
template <typename T>
class SnapshotPool {
public:
  SnapshotPool() = default;
  SnapshotPool(const SnapshotPool&) = delete;
  SnapshotPool& operator=(const SnapshotPool&) = delete;
  ~SnapshotPool() {
    // Free slots, and one acquired but never published, die now; held ones are orphaned
    // and die with their last owner.
    for (Slot* s : slots_)
      if (s == pending_ || s->state.exchange(kOrphan, std::memory_order_acq_rel) == kFree) delete s;
  }

  /// A free slot for writing (its previous content is kept, so storage is reused). Until
  /// publish() or abandon(), the slot counts as held.
  T& acquire() {
    pending_ = nullptr;
    for (Slot* s : slots_)
      if (s->state.load(std::memory_order_acquire) == kFree) {
        pending_ = s;
        break;
      }
    if (!pending_) {
      slots_.reserve(slots_.size() + 1);  // so that push_back cannot throw and leak the slot
      pending_ = new Slot;
      slots_.push_back(pending_);
    }
    pending_->state.store(kHeld, std::memory_order_relaxed);
    return pending_->value;
  }
  /// Publishes the slot taken by the last acquire().
  std::shared_ptr<const T> publish() {
    Slot* s = pending_;
    pending_ = nullptr;
    return std::shared_ptr<const T>(
        &s->value, [](const T*) {}, BlockAllocator<T>(s));
  }
  /// Gives the slot taken by the last acquire() back unpublished (after a failed build).
  void abandon() {
    if (pending_) pending_->state.store(kFree, std::memory_order_release);
    pending_ = nullptr;
  }
  std::size_t slots() const { return slots_.size(); }

private:
  static constexpr std::size_t kBlockBytes = 128;  // room for the shared_ptr control block
  enum : int { kFree = 0, kHeld = 1, kOrphan = 2 };
  struct Slot {
    T value;
    std::atomic<int> state{kFree};
    alignas(std::max_align_t) unsigned char block[kBlockBytes];
  };
  template <typename U>
  struct BlockAllocator {
    using value_type = U;
    Slot* slot;
    explicit BlockAllocator(Slot* s) : slot(s) {}
    template <typename V>
    BlockAllocator(const BlockAllocator<V>& o) : slot(o.slot) {}  // NOLINT: rebinding
    U* allocate(std::size_t n) {
      static_assert(sizeof(U) <= kBlockBytes && alignof(U) <= alignof(std::max_align_t),
                    "the shared_ptr control block does not fit the slot's block");
      if (n != 1) throw std::bad_alloc();
      return reinterpret_cast<U*>(slot->block);
    }
    // The last owner's last step: frees the slot for the writer, or deletes it if the pool
    // is gone (the control block in it is already destroyed).
    void deallocate(U*, std::size_t) {
      if (slot->state.exchange(kFree, std::memory_order_acq_rel) == kOrphan) delete slot;
    }
    template <typename V>
    bool operator==(const BlockAllocator<V>& o) const {
      return slot == o.slot;
    }
    template <typename V>
    bool operator!=(const BlockAllocator<V>& o) const {
      return slot != o.slot;
    }
  };
  std::vector<Slot*> slots_;  // owned, unless orphaned by the destructor
  Slot* pending_ = nullptr;
};

}  // namespace predmap
