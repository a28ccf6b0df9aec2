#include <numeric>

#include <gtest/gtest.h>

#include "gpu_test.hpp"
#include "suma/gpu/buffer.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/error.hpp"
#include "suma/gpu/pipeline.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/shaders/layouts.hpp"

namespace suma::gpu {

using test::GpuTest;

TEST_F(GpuTest, UploadDownloadRoundTripForEveryMemoryUsage) {
  std::vector<std::uint32_t> data(10000);
  std::iota(data.begin(), data.end(), 7u);
  for (MemoryUsage u : {MemoryUsage::DeviceLocal, MemoryUsage::HostUpload, MemoryUsage::HostReadback}) {
    Buffer b(ctx(), data.size() * 4, u, "roundtrip");
    b.uploadVector(data);
    EXPECT_EQ(b.downloadVector<std::uint32_t>(data.size()), data);
  }
}

TEST_F(GpuTest, FillAndCopyOnTheGpu) {
  Buffer a(ctx(), 4096, MemoryUsage::DeviceLocal, "a");
  Buffer b(ctx(), 4096, MemoryUsage::HostReadback, "b");
  CommandBuffer cmd(ctx());
  cmd.begin();
  cmd.fill(a, 0xDEADBEEFu);
  cmd.barrier();
  cmd.copy(a, b, 4096);
  cmd.barrier();
  cmd.end();
  cmd.submitAndWait();
  const auto out = b.downloadVector<std::uint32_t>(1024);
  for (std::uint32_t v : out) ASSERT_EQ(v, 0xDEADBEEFu);
}

TEST_F(GpuTest, OutOfRangeAccessIsAnError) {
  Buffer b(ctx(), 64, MemoryUsage::HostUpload, "small");
  std::vector<std::uint8_t> big(65);
  EXPECT_THROW(b.upload(big.data(), big.size()), VulkanError);
  EXPECT_THROW(b.upload(big.data(), 8, 60), VulkanError);
  EXPECT_THROW(Buffer(ctx(), 0, MemoryUsage::DeviceLocal, "empty"), VulkanError);
}

TEST_F(GpuTest, MovedBufferKeepsItsContents) {
  Buffer a(ctx(), 16, MemoryUsage::HostUpload, "a");
  const std::vector<std::uint32_t> v = {1, 2, 3, 4};
  a.uploadVector(v);
  Buffer b = std::move(a);
  EXPECT_EQ(b.downloadVector<std::uint32_t>(4), v);
}

TEST_F(GpuTest, PipelineChecksBuffersAndPushConstants) {
  const ComputePipeline p(ctx(), "preprocess/normal_map", 2, sizeof(shaders::glsl::PixelParams),
                          texelBindings(0));
  Buffer a(ctx(), 64, MemoryUsage::DeviceLocal, "a");
  CommandBuffer cmd(ctx());
  cmd.begin();
  shaders::glsl::PixelParams pp{};
  EXPECT_THROW(p.dispatch(cmd, {&a}, pp, 1), VulkanError);  // one buffer short
  EXPECT_THROW(p.dispatch(cmd, {&a, &a}, shaders::glsl::ProjectParams{}, 1), VulkanError);  // wrong push size
  cmd.end();
  EXPECT_THROW(ComputePipeline(ctx(), "no/such_shader", 1, 0), std::out_of_range);
}

TEST_F(GpuTest, TexelViewsCoverWholeTexels) {
  // Every buffer has an RGBA32UI view for the texel bindings (docs/decisions.md 36), covering
  // every byte: the allocation is rounded up to whole texels.
  Buffer a(ctx(), 100, MemoryUsage::DeviceLocal, "a");
  EXPECT_NE(a.texelView(), VkBufferView(VK_NULL_HANDLE));
  EXPECT_EQ(a.size(), 100u);
  EXPECT_EQ(a.texelBytes(), 112u);
  Buffer small(ctx(), 4, MemoryUsage::HostUpload, "small");
  EXPECT_EQ(small.texelBytes(), 16u);
  Buffer staging(ctx(), 100, MemoryUsage::HostUpload, "staging", TexelView::None);
  EXPECT_EQ(staging.texelView(), VkBufferView(VK_NULL_HANDLE));
  Buffer moved(std::move(a));
  EXPECT_NE(moved.texelView(), VkBufferView(VK_NULL_HANDLE));
  EXPECT_EQ(a.texelView(), VkBufferView(VK_NULL_HANDLE));  // NOLINT(bugprone-use-after-move): the claim
  // The last word of a buffer whose size is not a multiple of 16 is read through the view: the
  // group scan sums counts read as texels (1 + 2 + ... + 27 over 27 groups, 108 bytes).
  std::vector<std::uint32_t> counts(27);
  for (std::uint32_t g = 0; g < counts.size(); ++g) counts[g] = g + 1;
  Buffer count_buffer(ctx(), counts.size() * 4, MemoryUsage::HostUpload, "counts");
  count_buffer.uploadVector(counts);
  Buffer offsets(ctx(), (counts.size() + 1) * 4, MemoryUsage::HostReadback, "offsets");
  const ComputePipeline scan(ctx(), "mapping/scan_groups", 2, sizeof(shaders::glsl::ScanParams),
                             texelBindings(0));
  CommandBuffer cmd(ctx());
  cmd.begin();
  const shaders::glsl::ScanParams p{27u * 256u, 27u, 0u, 0u};
  scan.dispatch(cmd, {&count_buffer, &offsets}, p, 1);
  cmd.end();
  cmd.submitAndWait();
  const auto out = offsets.downloadVector<std::uint32_t>(counts.size() + 1);
  EXPECT_EQ(out[26], 26u * 27u / 2u);
  EXPECT_EQ(out[27], 27u * 28u / 2u);
  // A buffer without a view cannot take a texel binding.
  cmd.begin();
  EXPECT_THROW(scan.dispatch(cmd, {&staging, &offsets}, p, 1), VulkanError);
  cmd.end();
}

TEST_F(GpuTest, TimerMeasuresEachScope) {
  Buffer a(ctx(), 16 << 20, MemoryUsage::DeviceLocal, "a");
  CommandBuffer cmd(ctx());
  GpuTimer timer(ctx(), 4);
  cmd.begin();
  timer.reset(cmd);
  timer.begin(cmd, "fill");
  cmd.fill(a, 1u);
  cmd.barrier();
  timer.end(cmd);
  timer.begin(cmd, "empty");
  timer.end(cmd);
  EXPECT_THROW(timer.end(cmd), VulkanError);  // no open scope
  cmd.end();
  cmd.submitAndWait();
  const auto t = timer.read();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].first, "fill");
  EXPECT_GT(t[0].second, 0.0);  // 16 MiB fill takes measurable time
  EXPECT_GE(t[1].second, 0.0);
}

}  // namespace suma::gpu
