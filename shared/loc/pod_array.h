#pragma once

// A read-only array of trivially copyable elements that either owns them (an index built in
// memory) or views them inside a memory-mapped file that `keeper` keeps alive (a localization map
// or multi-index file loaded in place). The hot loops see one pointer either way.

#include <memory>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

namespace longmap::loc {

template <typename T>
class PodArray {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  PodArray() = default;
  explicit PodArray(std::vector<T> owned) : owned_(std::move(owned)), view_(owned_) {}
  PodArray(std::span<const T> view, std::shared_ptr<const void> keeper)
      : view_(view), keeper_(std::move(keeper)) {}

  PodArray(const PodArray& other) { *this = other; }
  PodArray& operator=(const PodArray& other) {
    if (this == &other) return *this;
    keeper_ = other.keeper_;
    if (other.owns()) {
      owned_ = other.owned_;
      view_ = owned_;
    } else {
      owned_.clear();
      view_ = other.view_;
    }
    return *this;
  }
  // A moved std::vector keeps its buffer, so the view stays valid in the destination.
  PodArray(PodArray&& other) noexcept
      : owned_(std::move(other.owned_)), view_(std::exchange(other.view_, {})),
        keeper_(std::move(other.keeper_)) {}
  PodArray& operator=(PodArray&& other) noexcept {
    owned_ = std::move(other.owned_);
    view_ = std::exchange(other.view_, {});
    keeper_ = std::move(other.keeper_);
    return *this;
  }

  const T* data() const { return view_.data(); }
  size_t size() const { return view_.size(); }
  bool empty() const { return view_.empty(); }
  const T& operator[](size_t i) const { return view_[i]; }
  const T& front() const { return view_.front(); }
  const T& back() const { return view_.back(); }
  auto begin() const { return view_.begin(); }
  auto end() const { return view_.end(); }
  std::span<const T> span() const { return view_; }

 private:
  bool owns() const { return !owned_.empty() && owned_.data() == view_.data(); }

  std::vector<T> owned_;
  std::span<const T> view_;
  std::shared_ptr<const void> keeper_;
};

}  // namespace longmap::loc
