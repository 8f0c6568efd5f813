#pragma once
// Base of the end-to-end CLI test fixtures: a fresh temporary folder per test, removed
// afterwards, with helpers to name and write files in it.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_support/temporary_directory.h"

namespace humanfit {

class CliTestFixture : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return folder_.file(name); }
  void writeText(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }

  testing::TemporaryDirectory folder_{"humanfit_cli_test"};
};

}  // namespace humanfit
