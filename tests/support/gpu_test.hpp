#pragma once
// Fixture for GPU tests: a Vulkan context with the validation layer on; any validation message
// fails the test.
#include <memory>

#include <gtest/gtest.h>

#include "suma/gpu/context.hpp"

namespace suma::test {

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  gpu::Context& ctx() { return *ctx_; }

 private:
  std::unique_ptr<gpu::Context> ctx_;
};

/// Options of every test context: the environment's device, validation forced on.
gpu::ContextOptions testContextOptions();

}  // namespace suma::test
