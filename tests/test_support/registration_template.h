#pragma once
// The registration template of the default model, built once per test process (its
// eigenbasis takes a few seconds) and shared by the registration tests.

#include "humanfit/registration/registration.h"
#include "test_support/default_model_body.h"

namespace humanfit::testing {

inline const RegistrationTemplate& defaultRegistrationTemplate() {
  static const RegistrationTemplate shared(defaultModel());
  return shared;
}

}  // namespace humanfit::testing
