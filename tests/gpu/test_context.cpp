#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/gpu/context.hpp"
#include "suma/gpu/error.hpp"

namespace suma::gpu {

using test::GpuTest;

TEST_F(GpuTest, ReportsTheSelectedDevice) {
  const DeviceInfo& d = ctx().info();
  EXPECT_FALSE(d.name.empty());
  EXPECT_FALSE(d.driver_name.empty());
  EXPECT_TRUE(d.suitable);
  EXPECT_TRUE(ctx().validationEnabled());
  EXPECT_GT(ctx().timestampPeriodNs(), 0.0);
  EXPECT_NE(ctx().cmdPushDescriptorSet, nullptr);
}

TEST(GpuContext, DefaultIsLavapipe) {
  ContextOptions o;  // not from the environment: the built-in default
  EXPECT_EQ(o.device, "lavapipe");
  o.validation = true;
  const Context ctx(o);
  EXPECT_EQ(ctx.info().type, "cpu");
  EXPECT_NE(ctx.info().name.find("llvmpipe"), std::string::npos);
  EXPECT_EQ(ctx.validationMessageCount(), 0u);
}

TEST(GpuContext, SelectsByIndexAutoAndName) {
  const auto devices = Context::listDevices();
  ASSERT_FALSE(devices.empty());
  for (const std::string sel : {"0", "auto", "llvm"}) {
    ContextOptions o;
    o.device = sel;
    o.validation = true;
    const Context ctx(o);
    EXPECT_TRUE(ctx.info().suitable) << sel;
    EXPECT_EQ(ctx.validationMessageCount(), 0u) << sel;
  }
}

TEST(GpuContext, UnknownDeviceIsATypedErrorListingTheDevices) {
  ContextOptions o;
  o.device = "no-such-gpu-9000";
  try {
    const Context ctx(o);
    FAIL() << "expected VulkanError";
  } catch (const VulkanError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no-such-gpu-9000"), std::string::npos) << what;
    EXPECT_NE(what.find("[0]"), std::string::npos) << what;
  }
  o.device = "999";
  EXPECT_THROW(Context{o}, VulkanError);
}

TEST(GpuContext, CheckNamesCallAndResult) {
  try {
    SUMA_VK(VK_ERROR_OUT_OF_DEVICE_MEMORY);
    FAIL();
  } catch (const VulkanError& e) {
    EXPECT_EQ(e.result(), VK_ERROR_OUT_OF_DEVICE_MEMORY);
    EXPECT_NE(std::string(e.what()).find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos);
  }
  EXPECT_NO_THROW(check(VK_SUCCESS, "vkNothing"));
}

}  // namespace suma::gpu
