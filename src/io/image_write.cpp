// PNG through stb_image_write (libstb-dev), EXR through OpenEXR (libopenexr-dev). Both write a
// temporary file next to the destination and rename it into place (atomic_file.h).
#include <cstring>
#include <filesystem>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>

#include "boxwood/core/error.h"
#include "boxwood/io/image.h"
#include "boxwood/io/atomic_file.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

namespace boxwood {

namespace {

void append_bytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(context);
    const auto* bytes = static_cast<const unsigned char*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

void write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb) {
    if (width <= 0 || height <= 0 || rgb.size() != std::size_t(width) * std::size_t(height) * 3)
        throw IoError(path + ": bad image size for PNG");
    std::vector<unsigned char> bytes;
    if (!stbi_write_png_to_func(append_bytes, &bytes, width, height, 3, rgb.data(), width * 3))
        throw IoError(path + ": PNG encoding failed");
    write_file_atomically(path, bytes.data(), bytes.size());
}

void write_exr(const std::string& path, int width, int height, const std::vector<ImageChannel>& channels) {
    const std::string temp = temp_name_beside(path);
    try {
        Imf::Header header(width, height);
        header.compression() = Imf::ZIP_COMPRESSION;
        Imf::FrameBuffer frame;
        for (const ImageChannel& c : channels) {
            if (c.values.size() != std::size_t(width) * std::size_t(height))
                throw IoError(path + ": channel " + c.name + " has the wrong size");
            header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
            frame.insert(c.name, Imf::Slice(Imf::FLOAT, (char*)c.values.data(), sizeof(float),
                                            sizeof(float) * std::size_t(width)));
        }
        Imf::OutputFile file(temp.c_str(), header);
        file.setFrameBuffer(frame);
        file.writePixels(height);
    } catch (const IoError&) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw;
    } catch (const std::exception& e) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw IoError(path + ": cannot write image: " + e.what());
    }
    commit_temp_file(temp, path);
}

void write_pfm(const std::string& path, int width, int height, std::span<const float> values) {
    if (width <= 0 || height <= 0 || values.size() != std::size_t(width) * std::size_t(height))
        throw IoError(path + ": bad image size for PFM");
    // Greyscale PFM: "Pf", the size, -1 (little-endian), then rows from the bottom up.
    std::string bytes = "Pf\n" + std::to_string(width) + " " + std::to_string(height) + "\n-1\n";
    const std::size_t header = bytes.size(), row = std::size_t(width) * sizeof(float);
    bytes.resize(header + row * std::size_t(height));
    for (int y = 0; y < height; ++y)
        std::memcpy(&bytes[header + row * std::size_t(height - 1 - y)], values.data() + std::size_t(y) * std::size_t(width), row);
    write_file_atomically(path, bytes.data(), bytes.size());
}

}  // namespace boxwood
