#include "boxwood/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "boxwood/core/error.h"

namespace boxwood {

namespace fs = std::filesystem;

std::string temp_name_beside(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    const std::string name = "." + p.filename().string() + ".boxwood-tmp." + std::to_string(::getpid()) +
                             "." + std::to_string(counter++);
    return (p.parent_path() / name).string();
}

void commit_temp_file(const std::string& temp, const std::string& path) {
    // fsync before rename: after a crash of the machine the final name holds the whole file or
    // the previous one, never an empty file (ext4 may reorder data and rename otherwise).
    const int fd = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
    const bool synced = fd >= 0 && ::fsync(fd) == 0;
    const int sync_errno = errno;
    if (fd >= 0) ::close(fd);
    std::error_code ec;
    if (!synced) {
        fs::remove(temp, ec);
        throw IoError(path + ": cannot write: " + std::strerror(sync_errno));
    }
    fs::rename(temp, path, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw IoError(path + ": cannot write: " + ec.message());
    }
}

void write_file_atomically(const std::string& path, const void* bytes, std::size_t size) {
    const std::string temp = temp_name_beside(path);
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(path + ": cannot write: " + std::strerror(errno));
    const char* p = static_cast<const char*>(bytes);
    std::size_t left = size;
    int write_errno = 0;
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            write_errno = n < 0 ? errno : ENOSPC;
            break;
        }
        p += n;
        left -= std::size_t(n);
    }
    if (::close(fd) != 0 && write_errno == 0) write_errno = errno;
    if (write_errno != 0) {
        std::error_code ec;
        fs::remove(temp, ec);
        throw IoError(path + ": cannot write: " + std::strerror(write_errno));
    }
    commit_temp_file(temp, path);
}

}  // namespace boxwood
