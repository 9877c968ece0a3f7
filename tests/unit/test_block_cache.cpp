// BlockCache (block_cache.h) keeps large freed blocks for the next request of the same size and
// alignment, within its limit, oldest out first, and frees them all on a request it cannot serve;
// AlignedAllocator hands arrays of 2 MiB or more through it, rounded up to whole 2 MiB pages.
#include <gtest/gtest.h>

#include <cstdint>
#include <new>
#include <vector>

#include "boxwood/core/aligned_allocator.h"
#include "boxwood/core/block_cache.h"

namespace boxwood {
namespace {

constexpr std::size_t MiB = std::size_t(1) << 20;

void* block(std::size_t bytes, std::size_t alignment) { return ::operator new(bytes, std::align_val_t(alignment)); }

TEST(BlockCache, GivesBackABlockOfTheSameSizeAndAlignmentOnce) {
    BlockCache cache(16 * MiB);
    void* a = block(4 * MiB, 2 * MiB);
    void* b = block(6 * MiB, 2 * MiB);
    ASSERT_TRUE(cache.keep(a, 4 * MiB, 2 * MiB));
    ASSERT_TRUE(cache.keep(b, 6 * MiB, 2 * MiB));
    EXPECT_EQ(cache.kept_bytes(), 10 * MiB);
    EXPECT_EQ(cache.take(6 * MiB, 2 * MiB), b);
    EXPECT_EQ(cache.take(4 * MiB, 2 * MiB), a);
    EXPECT_EQ(cache.kept_bytes(), 0u);
    EXPECT_EQ(cache.take(4 * MiB, 2 * MiB), nullptr);  // given out once only
    ::operator delete(a, std::align_val_t(2 * MiB));
    ::operator delete(b, std::align_val_t(2 * MiB));
}

TEST(BlockCache, ARequestItCannotServeFreesWhatItKeeps) {
    // Not a repeat of an earlier build: what the cache keeps is freed before the new block is made,
    // so one build's freed blocks do not stay on top of its later ones.
    for (std::size_t other_alignment : {std::size_t(2 * MiB), std::size_t(64)}) {
        BlockCache cache(16 * MiB);
        ASSERT_TRUE(cache.keep(block(4 * MiB, 2 * MiB), 4 * MiB, 2 * MiB));
        ASSERT_TRUE(cache.keep(block(2 * MiB, 2 * MiB), 2 * MiB, 2 * MiB));
        const std::size_t other_size = other_alignment == 64 ? 4 * MiB : 6 * MiB;  // another size or alignment
        EXPECT_EQ(cache.take(other_size, other_alignment), nullptr);
        EXPECT_EQ(cache.kept_bytes(), 0u);
        EXPECT_EQ(cache.take(4 * MiB, 2 * MiB), nullptr);
    }
}

TEST(BlockCache, KeepsWithinItsLimitDroppingTheOldestFirst) {
    BlockCache cache(6 * MiB);
    void* a = block(2 * MiB, 2 * MiB);
    void* b = block(2 * MiB, 2 * MiB);
    void* c = block(4 * MiB, 2 * MiB);
    ASSERT_TRUE(cache.keep(a, 2 * MiB, 2 * MiB));
    ASSERT_TRUE(cache.keep(b, 2 * MiB, 2 * MiB));
    ASSERT_TRUE(cache.keep(c, 4 * MiB, 2 * MiB));  // 8 MiB would pass 6: a (the oldest) is freed
    EXPECT_EQ(cache.kept_bytes(), 6 * MiB);
    EXPECT_EQ(cache.take(2 * MiB, 2 * MiB), b);  // the newest of its size: a is gone, b remains
    EXPECT_EQ(cache.kept_bytes(), 4 * MiB);       // c
    void* big = block(8 * MiB, 2 * MiB);
    EXPECT_FALSE(cache.keep(big, 8 * MiB, 2 * MiB));  // over the limit alone: the caller frees it
    ::operator delete(big, std::align_val_t(2 * MiB));
    EXPECT_EQ(cache.kept_bytes(), 4 * MiB);  // c
    cache.release();
    EXPECT_EQ(cache.kept_bytes(), 0u);
    EXPECT_EQ(cache.take(4 * MiB, 2 * MiB), nullptr);
    ::operator delete(b, std::align_val_t(2 * MiB));
}

TEST(BlockCache, AZeroLimitKeepsNothing) {
    BlockCache cache(0);
    void* a = block(2 * MiB, 2 * MiB);
    EXPECT_FALSE(cache.keep(a, 2 * MiB, 2 * MiB));
    ::operator delete(a, std::align_val_t(2 * MiB));
}

TEST(BlockCache, AlignedAllocatorReusesAFreedArrayOfNearlyTheSameSize) {
    if (BlockCache::instance().limit_bytes() < 8 * MiB) GTEST_SKIP() << "the cache is off (ASan or BOXWOOD_BLOCK_CACHE_MB)";
    using Vec = std::vector<float, AlignedAllocator<float, 64, false>>;
    const void* first;
    {
        Vec v(3 * MiB / sizeof(float) + 5);  // 3 MiB and a little: two whole 2 MiB pages
        first = v.data();
#if defined(__linux__)
        EXPECT_EQ(reinterpret_cast<std::uintptr_t>(first) % (2 * MiB), 0u);  // a huge page's alignment
#endif
    }
    EXPECT_EQ(BlockCache::instance().kept_bytes(), 4 * MiB);
    Vec small(1000);  // small arrays do not go through the cache: it keeps its block
    EXPECT_EQ(BlockCache::instance().kept_bytes(), 4 * MiB);
    Vec w(3 * MiB / sizeof(float) + 1000);  // the same two pages
    EXPECT_EQ(static_cast<const void*>(w.data()), first);
    w = Vec();
    release_cached_blocks();
    EXPECT_EQ(BlockCache::instance().kept_bytes(), 0u);
}

}  // namespace
}  // namespace boxwood
