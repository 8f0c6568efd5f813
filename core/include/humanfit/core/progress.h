#pragma once
// Progress reporting for long library calls. Library code never prints; it calls this
// callback, which the CLI turns into a progress bar on a terminal and plain lines otherwise.

#include <functional>
#include <string>

namespace humanfit {

// stage: what is being done ("sampling bodies"); fraction: 0..1 of that stage, or a
// negative value when the stage's length is unknown. A stage that works on several threads
// may call it from any of them, but never from two at once.
using ProgressCallback = std::function<void(const std::string& stage, double fraction)>;

}  // namespace humanfit
