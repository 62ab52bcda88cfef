// The I-frames a side keeps (the encoder and every decoder alike): by id, newest last, the oldest
// dropped beyond the capacity, so both sides hold the same references. Each is kept with its
// R_I, built once when the I-frame arrives (its planes depend only on the I-frame and the rules)
// and shared by every frame predicted from it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>

#include "ibr/frame.h"
#include "ibr/image_based_renderer.h"
#include "ibr/references.h"

namespace ibr {

class IFrameCache {
 public:
  explicit IFrameCache(int capacity) : capacity_(std::max(1, capacity)) {}
  void Add(uint32_t id, std::shared_ptr<const Frame> frame, const Box3& bounds,
           const PredictionSettings& settings) {
    auto renderer = std::make_shared<const ImageBasedRenderer>(*frame, bounds, settings);
    entries_.push_back({id, std::move(frame), std::move(renderer)});
    while (static_cast<int>(entries_.size()) > capacity_) entries_.pop_front();
  }
  // The frame with this id, or nullptr.
  const Frame* Find(uint32_t id) const {
    const Entry* e = FindEntry(id);
    return e ? e->frame.get() : nullptr;
  }
  // R_I on the frame with this id, or nullptr.
  const ImageBasedRenderer* FindRenderer(uint32_t id) const {
    const Entry* e = FindEntry(id);
    return e ? e->renderer.get() : nullptr;
  }
  // R_I on each of `refs` into `out` (primary first); the first id not cached, if any.
  std::optional<uint32_t> FindRenderers(const References& refs,
                                        const ImageBasedRenderer* out[2]) const {
    for (int k = 0; k < refs.count(); ++k)
      if (!(out[k] = FindRenderer(refs[k]))) return refs[k];
    return std::nullopt;
  }
  bool empty() const { return entries_.empty(); }
  // The newest entry's id; the cache must not be empty.
  uint32_t newestId() const { return entries_.back().id; }

 private:
  struct Entry {
    uint32_t id;
    std::shared_ptr<const Frame> frame;  // outlives its renderer, which refers to it
    std::shared_ptr<const ImageBasedRenderer> renderer;
  };
  const Entry* FindEntry(uint32_t id) const {
    for (const auto& e : entries_)
      if (e.id == id) return &e;
    return nullptr;
  }
  int capacity_;
  std::deque<Entry> entries_;
};

}  // namespace ibr
