#pragma once
/// \file block_cache.h
/// Large blocks that AlignedAllocator frees are kept mapped for the next request of the same
/// size, up to a limit. A program that builds again and again (the bench, an animation) then
/// writes into pages it already has. A fresh block costs a page fault per page, and a 2 MiB huge
/// page's fault zeroes 2 MiB; at two threads both threads fault at once. Repeated two-thread
/// builds of the diorama and the bunny took 0.92x as long with the blocks kept (performance.md,
/// part 21). Embree's allocator keeps its memory in the same way.
///
/// The limit is BOXWOOD_BLOCK_CACHE_MB megabytes (read once; default 256, 0 turns the cache
/// off); the oldest blocks go first when it is reached, and all of them when a request of another
/// size comes (take()), so a single build peaks no higher than without the cache.
/// release_cached_blocks() frees them all.
/// Under AddressSanitizer the cache is off, so freed blocks stay poisoned.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <new>
#include <utility>
#include <vector>

namespace boxwood {

class BlockCache {
public:
    /// The process's cache (never destroyed, so a block freed during static destruction still
    /// finds it).
    static BlockCache& instance() {
        static BlockCache* cache = new BlockCache(limit_from_environment());
        return *cache;
    }

    explicit BlockCache(std::size_t limit_bytes) : limit_(limit_bytes) {}
    BlockCache(const BlockCache&) = delete;
    BlockCache& operator=(const BlockCache&) = delete;
    ~BlockCache() { release(); }

    /// A kept block of exactly `bytes` and `alignment` (the newest one), or null after freeing
    /// every kept block. A request the cache cannot serve is not a repeat of an earlier build's, so
    /// what it keeps is not about to be reused; freed before the new block is made, it leaves a
    /// single build's peak memory where it is without the cache (the blocks one build frees while
    /// it runs would otherwise stay on top of the ones it then makes).
    void* take(std::size_t bytes, std::size_t alignment) {
        std::vector<Block> all;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            for (std::size_t i = blocks_.size(); i-- > 0;) {
                if (blocks_[i].bytes != bytes || blocks_[i].alignment != alignment) continue;
                void* p = blocks_[i].p;
                blocks_.erase(blocks_.begin() + std::ptrdiff_t(i));
                kept_ -= bytes;
                return p;
            }
            all.swap(blocks_);
            kept_ = 0;
        }
        free_all(all);
        return nullptr;
    }

    /// Keeps block `p` (from ::operator new(bytes, align_val_t(alignment))) for take(), freeing
    /// the oldest kept blocks while the total would pass the limit. False (nothing kept) when the
    /// block alone is over the limit: the caller frees it.
    bool keep(void* p, std::size_t bytes, std::size_t alignment) {
        if (bytes > limit_) return false;
        std::vector<Block> evicted;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            std::size_t drop = 0;
            while (kept_ + bytes > limit_) kept_ -= blocks_[drop++].bytes;
            evicted.assign(blocks_.begin(), blocks_.begin() + std::ptrdiff_t(drop));
            blocks_.erase(blocks_.begin(), blocks_.begin() + std::ptrdiff_t(drop));
            blocks_.push_back({p, bytes, alignment});
            kept_ += bytes;
        }
        free_all(evicted);
        return true;
    }

    /// Frees every kept block.
    void release() {
        std::vector<Block> all;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            all.swap(blocks_);
            kept_ = 0;
        }
        free_all(all);
    }

    std::size_t kept_bytes() {
        std::lock_guard<std::mutex> lock(mutex_);
        return kept_;
    }
    std::size_t limit_bytes() const { return limit_; }

private:
    struct Block {
        void* p;
        std::size_t bytes, alignment;
    };

    static void free_all(const std::vector<Block>& blocks) {
        for (const Block& b : blocks) ::operator delete(b.p, std::align_val_t(b.alignment));
    }

    static std::size_t limit_from_environment() {
#if defined(__SANITIZE_ADDRESS__)
        return 0;
#else
        const char* mb = std::getenv("BOXWOOD_BLOCK_CACHE_MB");
        if (!mb || !*mb) return std::size_t(256) << 20;
        char* end = nullptr;
        const unsigned long long v = std::strtoull(mb, &end, 10);
        if (*end != '\0' || v > (1ull << 24)) {
            std::fprintf(stderr, "boxwood: BOXWOOD_BLOCK_CACHE_MB=%s is not a number of megabytes (0 to 16777216); "
                                 "the block cache keeps its default, 256 MB\n", mb);
            return std::size_t(256) << 20;
        }
        return std::size_t(v) << 20;
#endif
    }

    std::mutex mutex_;
    std::vector<Block> blocks_;  ///< oldest first
    std::size_t kept_ = 0;
    const std::size_t limit_;
};

/// Frees the blocks the cache keeps (a program done building that wants its memory back).
inline void release_cached_blocks() { BlockCache::instance().release(); }

}  // namespace boxwood
