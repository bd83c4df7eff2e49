// OpenEXR output of linear images (`render` writes <camera>.exr beside the
// PFM: interface.md, "What render writes"), through an in-memory stream so
// that the bytes go to the output set like every other file.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <vector>

#include "core/error.h"
#include "core/image.h"

namespace radsim {

namespace {

// An Imf::OStream over a string.
class StringStream : public Imf::OStream {
  public:
    StringStream() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        if (pos_ + size_t(n) > data_.size()) data_.resize(pos_ + size_t(n));
        std::memcpy(&data_[pos_], c, size_t(n));
        pos_ += size_t(n);
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = size_t(pos); }
    std::string take() { return std::move(data_); }

  private:
    std::string data_;
    size_t pos_ = 0;
};

}  // namespace

std::string exr_data(const Image& img) {
    const int w = std::max(img.width, 1), h = std::max(img.height, 1);
    std::vector<float> r(size_t(w) * size_t(h), 0.f), g(r.size(), 0.f), b(r.size(), 0.f);
    for (size_t i = 0; i < img.pixels.size() && i < r.size(); ++i) {
        r[i] = float(img.pixels[i].r);
        g[i] = float(img.pixels[i].g);
        b[i] = float(img.pixels[i].b);
    }
    Imf::Header header(w, h);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
    Imf::FrameBuffer fb;
    const size_t xs = sizeof(float), ys = sizeof(float) * size_t(w);
    fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.data()), xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(g.data()), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(b.data()), xs, ys));
    StringStream out;
    {
        Imf::OutputFile file(out, header);
        file.setFrameBuffer(fb);
        file.writePixels(h);
    }
    return out.take();
}

Image read_exr(const std::string& path) {
    try {
        Imf::InputFile file(path.c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        std::vector<float> r(size_t(w) * size_t(h)), g(r.size()), b(r.size());
        Imf::FrameBuffer fb;
        const size_t xs = sizeof(float), ys = sizeof(float) * size_t(w);
        const ptrdiff_t origin = -(ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * w);
        fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.data() + origin), xs, ys));
        fb.insert("G", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(g.data() + origin), xs, ys));
        fb.insert("B", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(b.data() + origin), xs, ys));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        Image img(w, h);
        for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = Rgb(r[i], g[i], b[i]);
        return img;
    } catch (const std::exception& e) {
        throw InputError(path + ": not a readable OpenEXR image (" + e.what() + ")");
    }
}

}  // namespace radsim
