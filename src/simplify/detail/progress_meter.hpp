#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>

namespace meshlod::detail {

/// SimplifySettings::progress for a run that removes faces from `initial_faces` down to `target`: the callback
/// is called about every 1 % of that work with the fraction done.
class ProgressMeter {
 public:
  ProgressMeter(const std::function<bool(double)>& callback, std::size_t initial_faces, std::size_t target)
      : callback_(callback),
        initial_(initial_faces),
        work_(initial_faces > target ? initial_faces - target : 0),
        step_(std::max<std::size_t>(1, work_ / 100)),
        next_(initial_faces > step_ ? initial_faces - step_ : 0) {}

  /// Reports `faces` if another step is done; false when the callback asks to stop.
  [[nodiscard]] bool update(std::size_t faces) {
    if (!callback_ || faces > next_) return true;
    next_ = faces > step_ ? faces - step_ : 0;
    const double done = work_ > 0 ? static_cast<double>(initial_ - faces) / static_cast<double>(work_) : 1.0;
    return callback_(std::min(1.0, done));
  }

 private:
  const std::function<bool(double)>& callback_;
  std::size_t initial_, work_, step_, next_;
};

}  // namespace meshlod::detail
