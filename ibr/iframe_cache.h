// The I-frames a side keeps (the encoder and every decoder alike): by id, newest last, the oldest
// dropped beyond the capacity, so both sides hold the same references.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>

#include "ibr/frame.h"

namespace ibr {

class IFrameCache {
 public:
  explicit IFrameCache(int capacity) : capacity_(std::max(1, capacity)) {}
  void Add(uint32_t id, std::shared_ptr<const Frame> frame) {
    entries_.push_back({id, std::move(frame)});
    while (static_cast<int>(entries_.size()) > capacity_) entries_.pop_front();
  }
  // The frame with this id, or nullptr.
  const Frame* Find(uint32_t id) const {
    for (const auto& e : entries_)
      if (e.id == id) return e.frame.get();
    return nullptr;
  }
  bool empty() const { return entries_.empty(); }
  // The newest entry; the cache must not be empty.
  uint32_t newestId() const { return entries_.back().id; }
  const Frame& newest() const { return *entries_.back().frame; }

 private:
  struct Entry {
    uint32_t id;
    std::shared_ptr<const Frame> frame;
  };
  int capacity_;
  std::deque<Entry> entries_;
};

}  // namespace ibr
