#pragma once
// The default model's registration template, built once on first use (before a benchmark's
// first case starts its clock) and shared by every case.
#include "bench_support.h"
#include "humanfit/registration/registration.h"

namespace humanfit::bench {

inline const RegistrationTemplate& sharedTemplate() {
  static const RegistrationTemplate shared(defaultModel());
  return shared;
}

}  // namespace humanfit::bench
