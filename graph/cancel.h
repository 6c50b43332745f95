#pragma once
// Cancellation and progress reporting shared by the engine and every long algorithm.
#include <atomic>
#include <functional>
#include <memory>

#include "error.h"

namespace mg {

// A shared flag: the owner of a job cancels it, the job polls it at convenient points.
class CancelToken {
public:
    CancelToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
    void cancel() const { flag_->store(true, std::memory_order_relaxed); }
    bool isCancelled() const { return flag_->load(std::memory_order_relaxed); }
    void checkCancelled() const {
        if (isCancelled()) throw Cancelled();
    }

private:
    std::shared_ptr<std::atomic<bool>> flag_;
};

// Progress in [0,1] of the current piece of work; may be called from any thread.
using ProgressFn = std::function<void(float)>;

}  // namespace mg
