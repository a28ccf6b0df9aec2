// The validation layer really reports misuse: "zero messages" in the other tests means something.
#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"

namespace suma::gpu {

TEST(GpuValidation, MisuseIsCounted) {
  ContextOptions o = test::testContextOptions();
  Context ctx(o);
  Buffer a(ctx, 64, MemoryUsage::DeviceLocal, "misused");
  CommandBuffer cmd(ctx);
  cmd.begin();
  // VUID-vkCmdFillBuffer-dstOffset-00025: the offset must be a multiple of 4. Recorded, never submitted.
  vkCmdFillBuffer(cmd.handle(), a.handle(), 2, 8, 0u);
  cmd.end();
  EXPECT_GE(ctx.validationMessageCount(), 1u);
  const auto msgs = ctx.validationMessages();
  ASSERT_FALSE(msgs.empty());
  EXPECT_NE(msgs.front().find("dstOffset"), std::string::npos) << msgs.front();
}

}  // namespace suma::gpu
