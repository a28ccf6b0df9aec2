#include "gpu_test.hpp"

namespace suma::test {

gpu::ContextOptions testContextOptions() {
  gpu::ContextOptions o = gpu::ContextOptions::fromEnvironment();
  o.validation = true;
  return o;
}

void GpuTest::SetUp() { ctx_ = std::make_unique<gpu::Context>(testContextOptions()); }

void GpuTest::TearDown() {
  if (!ctx_) return;
  const auto messages = ctx_->validationMessages();
  EXPECT_TRUE(messages.empty()) << messages.size() << " validation message(s), first: " << messages.front();
  ctx_.reset();
}

}  // namespace suma::test
