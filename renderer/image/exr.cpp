#include "image/exr.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <thread>

#include <Imath/half.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include "error.h"
#include "image/atomic_file.h"
#include "image/exr_stream.h"
#include "vk/resources.h"  // HostVector: large, not zeroed, in huge pages

namespace shadelab {
namespace {

constexpr const char* kChannels[4] = {"R", "G", "B", "A"};

void useAllCores()
{
  static const bool once = [] {
    Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
    return true;
  }();
  (void)once;
}

// Half's largest finite value; anything above would become Inf in the file.
float toStorable(float v)
{
  if (!std::isfinite(v)) return std::isnan(v) ? 0.0f : (v > 0 ? 65504.0f : -65504.0f);
  return v;
}

}  // namespace

std::string_view toString(ExrCompression c)
{
  switch (c) {
    case ExrCompression::None: return "none";
    case ExrCompression::Rle: return "rle";
    case ExrCompression::Zip: return "zip";
    case ExrCompression::Piz: return "piz";
  }
  return "?";
}

std::optional<ExrCompression> parseExrCompression(std::string_view s)
{
  for (ExrCompression c : {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zip, ExrCompression::Piz})
    if (toString(c) == s) return c;
  return std::nullopt;
}

void writeExr(const std::filesystem::path& path, const std::vector<ExrLayer>& layers, ExrPixelType type,
              const ExrAttributes& attributes, ExrCompression compression, const std::vector<ExrChannel>& channels,
              const std::optional<ExrWindow>& window)
{
  if (layers.empty()) throw Error(path.string() + ": no image to write");
  useAllCores();
  const int w = int(layers[0].width), h = int(layers[0].height);
  // OpenEXR addresses a slice's pixels by their coordinates in the whole image: the buffers of a
  // window's pixels start (x + y w) pixels before their first one.
  const int x0 = window ? int(window->x) : 0, y0 = window ? int(window->y) : 0;
  const ptrdiff_t origin = ptrdiff_t(x0) + ptrdiff_t(y0) * w;
  {
    Imf::Header header = window
                           ? Imf::Header(Imath::Box2i({0, 0}, {int(window->displayWidth) - 1, int(window->displayHeight) - 1}),
                                         Imath::Box2i({x0, y0}, {x0 + w - 1, y0 + h - 1}))
                           : Imf::Header(w, h);
    switch (compression) {
      case ExrCompression::None: header.compression() = Imf::NO_COMPRESSION; break;
      case ExrCompression::Rle: header.compression() = Imf::RLE_COMPRESSION; break;
      case ExrCompression::Zip:
        header.compression() = Imf::ZIP_COMPRESSION;
        header.zipCompressionLevel() = 1;
        break;
      case ExrCompression::Piz: header.compression() = Imf::PIZ_COMPRESSION; break;
    }
    for (const auto& [name, value] : attributes) {
      if (const auto* s = std::get_if<std::string>(&value))
        header.insert(name, Imf::StringAttribute(*s));
      else if (const auto* d = std::get_if<double>(&value))
        header.insert(name, Imf::DoubleAttribute(*d));
      else if (const auto* m = std::get_if<glm::mat4>(&value)) {
        // glm is column-major; OpenEXR's M44f is indexed [row][column].
        Imath::M44f em;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c)
            em[r][c] = (*m)[c][r];
        header.insert(name, Imf::M44fAttribute(em));
      }
    }
    const Imf::PixelType pixelType = type == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT;
    Imf::FrameBuffer fb;
    // Converted copies: not zeroed before they are written, in huge pages, converted in parallel.
    std::vector<HostVector<half>> halves;
    std::vector<HostVector<float>> floats;
    auto convert = [](size_t n, auto&& one) {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n, size_t(1) << 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i)
          one(i);
      });
    };
    for (const ExrLayer& layer : layers) {
      if (int(layer.width) != w || int(layer.height) != h)
        throw Error(path.string() + ": layer '" + layer.name + "' has a different size");
      const size_t n = size_t(w) * size_t(h) * 4;
      const std::string prefix = layer.name.empty() ? "" : layer.name + ".";
      char* base = nullptr;
      size_t elem = 0;
      if (type == ExrPixelType::Half && layer.rgbaHalf) {
        base = reinterpret_cast<char*>(const_cast<uint16_t*>(layer.rgbaHalf));  // OpenEXR only reads it
        elem = sizeof(half);
      } else if (layer.rgbaHalf) {
        auto& buf = floats.emplace_back(n);
        convert(n, [&](size_t i) { buf[i] = toStorable(float(half(half::FromBits, layer.rgbaHalf[i]))); });
        base = reinterpret_cast<char*>(buf.data());
        elem = sizeof(float);
      } else if (type == ExrPixelType::Half) {
        auto& buf = halves.emplace_back(n);
        convert(n, [&](size_t i) { buf[i] = half(std::clamp(toStorable(layer.rgba[i]), -65504.0f, 65504.0f)); });
        base = reinterpret_cast<char*>(buf.data());
        elem = sizeof(half);
      } else {
        auto& buf = floats.emplace_back(n);
        convert(n, [&](size_t i) { buf[i] = toStorable(layer.rgba[i]); });
        base = reinterpret_cast<char*>(buf.data());
        elem = sizeof(float);
      }
      for (int c = 0; c < 4; ++c) {
        const std::string channel = prefix + kChannels[c];
        header.channels().insert(channel, Imf::Channel(pixelType));
        fb.insert(channel, Imf::Slice(pixelType, base + c * elem - origin * ptrdiff_t(4 * elem), 4 * elem, 4 * elem * size_t(w)));
      }
    }
    for (const ExrChannel& ch : channels) {
      const size_t n = size_t(w) * size_t(h);
      if (ch.uints) {
        header.channels().insert(ch.name, Imf::Channel(Imf::UINT));
        fb.insert(
          ch.name,
          Imf::Slice(Imf::UINT, reinterpret_cast<char*>(const_cast<uint32_t*>(ch.uints)) - origin * ptrdiff_t(ch.stride * 4),
                     ch.stride * 4, ch.stride * 4 * size_t(w)));
        continue;
      }
      header.channels().insert(ch.name, Imf::Channel(pixelType));
      if (type == ExrPixelType::Half) {
        auto& buf = halves.emplace_back(n);
        for (size_t i = 0; i < n; ++i)
          buf[i] = half(std::clamp(toStorable(ch.floats[i * ch.stride]), -65504.0f, 65504.0f));
        fb.insert(ch.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(buf.data()) - origin * ptrdiff_t(sizeof(half)),
                                      sizeof(half), sizeof(half) * size_t(w)));
      } else {
        auto& buf = floats.emplace_back(n);
        for (size_t i = 0; i < n; ++i)
          buf[i] = toStorable(ch.floats[i * ch.stride]);
        fb.insert(ch.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(buf.data()) - origin * ptrdiff_t(sizeof(float)),
                                      sizeof(float), sizeof(float) * size_t(w)));
      }
    }
    OutputWriter out(path);
    WriterStream stream(out);
    try {
      Imf::OutputFile file(stream, header);
      file.setFrameBuffer(fb);
      file.writePixels(h);  // the dataWindow's rows
    } catch (const std::exception& e) {
      throw Error(stream.error().empty() ? path.string() + ": cannot write the EXR file: " + e.what() : stream.error());
    }
    stream.finish();
    out.commit();
  }
}

ExrImage readExr(const std::filesystem::path& path)
{
  useAllCores();
  ExrImage img;
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow(), display = file.header().displayWindow();
    img.width = uint32_t(dw.max.x - dw.min.x + 1);
    img.height = uint32_t(dw.max.y - dw.min.y + 1);
    img.window = {.displayWidth = uint32_t(display.max.x - display.min.x + 1),
                  .displayHeight = uint32_t(display.max.y - display.min.y + 1),
                  .x = uint32_t(dw.min.x - display.min.x),
                  .y = uint32_t(dw.min.y - display.min.y)};
    for (auto it = file.header().begin(); it != file.header().end(); ++it) {
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        img.attributes[it.name()] = s->value();
      else if (const auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&it.attribute()))
        img.attributes[it.name()] = d->value();
      else if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&it.attribute())) {
        glm::mat4 gm;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c)
            gm[c][r] = m->value()[r][c];
        img.attributes[it.name()] = gm;
      }
    }
    std::set<std::string> layerNames;
    const Imf::ChannelList& channels = file.header().channels();
    auto split = [](const std::string& name) {
      const auto dot = name.rfind('.');
      return dot == std::string::npos ? std::pair<std::string, std::string>{"", name}
                                      : std::pair{name.substr(0, dot), name.substr(dot + 1)};
    };
    // RGBA layers: the unnamed one where it has R, named ones with R and A (not "Albedo.R").
    for (auto c = channels.begin(); c != channels.end(); ++c) {
      const auto [layer, base] = split(c.name());
      if (base == "R" && (layer.empty() || channels.findChannel(layer + ".A"))) layerNames.insert(layer);
    }
    Imf::FrameBuffer fb;
    const size_t pixels = size_t(img.width) * img.height;
    const size_t origin = size_t(dw.min.x) + size_t(dw.min.y) * img.width;
    std::map<std::string, std::vector<uint32_t>> uints;
    for (auto c = channels.begin(); c != channels.end(); ++c) {
      const std::string name = c.name();
      const Imf::PixelType t = c.channel().type;
      if (t != Imf::UINT) img.type = t == Imf::HALF ? ExrPixelType::Half : ExrPixelType::Float;
      img.channelTypes[name] = t == Imf::UINT   ? ExrImage::ChannelType::Uint
                               : t == Imf::HALF ? ExrImage::ChannelType::Half
                                                : ExrImage::ChannelType::Float;
      const auto [layer, base] = split(name);
      if (layerNames.contains(layer) && base.size() == 1 && std::string_view("RGBA").find(base[0]) != std::string_view::npos)
        continue;  // read into its layer below
      if (t == Imf::UINT) {
        auto& buf = uints[name];
        buf.assign(pixels, 0u);
        fb.insert(name, Imf::Slice(Imf::UINT, reinterpret_cast<char*>(buf.data()) - origin * sizeof(uint32_t), sizeof(uint32_t),
                                   sizeof(uint32_t) * img.width));
      } else {
        auto& buf = img.channels[name];
        buf.assign(pixels, 0.0f);
        fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(buf.data()) - origin * sizeof(float), sizeof(float),
                                   sizeof(float) * img.width));
      }
    }
    const size_t n = size_t(img.width) * img.height * 4;
    for (const std::string& layer : layerNames) {
      auto& buf = img.layers[layer];
      buf.assign(n, 0.0f);
      const std::string prefix = layer.empty() ? "" : layer + ".";
      for (int c = 0; c < 4; ++c) {
        char* base =
          reinterpret_cast<char*>(buf.data() + c) - (size_t(dw.min.x) + size_t(dw.min.y) * img.width) * 4 * sizeof(float);
        fb.insert(prefix + kChannels[c],
                  Imf::Slice(Imf::FLOAT, base, 4 * sizeof(float), 4 * sizeof(float) * img.width, 1, 1, c == 3 ? 1.0 : 0.0));
      }
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    for (const auto& [name, buf] : uints)
      img.channels[name].assign(buf.begin(), buf.end());
  } catch (const std::exception& e) {
    throw Error(path.string() + ": cannot read the EXR file: " + e.what());
  }
  return img;
}

}  // namespace shadelab
