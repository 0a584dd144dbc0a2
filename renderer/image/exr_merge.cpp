#include "image/exr_merge.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfChannelListAttribute.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfBoxAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>

#include "error.h"
#include "image/exr_stream.h"

namespace shadelab {
namespace {

// What differs from tile to tile: their box, their time, and the window OpenEXR keeps itself.
bool perTile(const std::string& name)
{
  return name == "dataWindow" || name == "renderTimeSeconds" || name == "shadelabTile" || name == "shadelabRegion" ||
         name == "compression" || name == "chunkCount";
}

// An attribute's value as text, for the comparison and the message; nullopt for a kind not compared.
std::optional<std::string> valueOf(const Imf::Attribute& a)
{
  char buf[64];
  if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a)) return "'" + s->value() + "'";
  if (const auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&a)) {
    std::snprintf(buf, sizeof(buf), "%.17g", d->value());
    return buf;
  }
  if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a)) {
    std::snprintf(buf, sizeof(buf), "%.9g", double(f->value()));
    return buf;
  }
  if (const auto* v = dynamic_cast<const Imf::V2fAttribute*>(&a)) {
    std::snprintf(buf, sizeof(buf), "(%.9g, %.9g)", double(v->value().x), double(v->value().y));
    return buf;
  }
  if (const auto* b = dynamic_cast<const Imf::Box2iAttribute*>(&a)) {
    std::snprintf(buf, sizeof(buf), "(%d, %d)-(%d, %d)", b->value().min.x, b->value().min.y, b->value().max.x, b->value().max.y);
    return buf;
  }
  if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&a)) {
    std::string s;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buf, sizeof(buf), "%s%.9g", s.empty() ? "" : " ", double(m->value()[r][c]));
        s += buf;
      }
    return s;
  }
  if (const auto* c = dynamic_cast<const Imf::ChannelListAttribute*>(&a)) {
    std::string s;
    for (auto it = c->value().begin(); it != c->value().end(); ++it)
      s += std::string(s.empty() ? "" : ", ") + it.name() + ":" + std::to_string(int(it.channel().type));
    return s;
  }
  return std::nullopt;
}

// The attributes two tiles of one render share, by name.
std::map<std::string, std::string> sharedAttributes(const Imf::Header& h)
{
  std::map<std::string, std::string> m;
  for (auto it = h.begin(); it != h.end(); ++it)
    if (!perTile(it.name()))
      if (auto v = valueOf(it.attribute())) m[it.name()] = *v;
  return m;
}

size_t bytesOf(Imf::PixelType t) { return t == Imf::HALF ? 2 : 4; }

}  // namespace

MergedImage mergeExrTiles(const std::vector<std::filesystem::path>& tiles, const std::filesystem::path& out)
{
  if (tiles.empty()) throw Error("merge: no tiles given");
  std::vector<std::unique_ptr<Imf::InputFile>> files;
  for (const auto& t : tiles) {
    try {
      files.push_back(std::make_unique<Imf::InputFile>(t.c_str()));
    } catch (const std::exception& e) {
      throw Error(t.string() + ": not a readable EXR tile: " + e.what());
    }
  }
  const Imf::Header& first = files[0]->header();
  const Imath::Box2i display = first.displayWindow();
  if (display.min.x != 0 || display.min.y != 0) throw Error(tiles[0].string() + ": the whole image does not start at (0, 0)");
  const uint32_t width = uint32_t(display.max.x + 1), height = uint32_t(display.max.y + 1);
  const auto shared = sharedAttributes(first);
  double renderSeconds = 0.0;
  // Which tile covers each pixel, rows at a time: tiles are boxes, so a row's coverage is a set of
  // column intervals; a per-pixel owner map is simplest and at 8K still only 130 MB of int32.
  std::vector<int32_t> owner(size_t(width) * height, -1);
  for (size_t i = 0; i < files.size(); ++i) {
    const Imf::Header& h = files[i]->header();
    const std::string name = tiles[i].string();
    if (h.displayWindow() != display)
      throw Error(name + ": its whole image is " + std::to_string(h.displayWindow().max.x + 1) + "x" +
                  std::to_string(h.displayWindow().max.y + 1) + ", " + tiles[0].string() + "'s " + std::to_string(width) + "x" +
                  std::to_string(height) + ": not a tile of the same render");
    const auto mine = sharedAttributes(h);
    for (const auto& [key, value] : shared) {
      const auto it = mine.find(key);
      if (it == mine.end())
        throw Error(name + ": has no '" + key + "' attribute, which " + tiles[0].string() +
                    " has: not a tile of the same render");
      if (it->second != value)
        throw Error(name + ": " + key + " " + it->second + " differs from " + tiles[0].string() + "'s " + value +
                    ": not a tile of the same render");
    }
    for (const auto& [key, value] : mine)
      if (!shared.contains(key))
        throw Error(name + ": has a '" + key + "' attribute, which " + tiles[0].string() +
                    " has not: not a tile of the same render");
    if (const auto* t = h.findTypedAttribute<Imf::DoubleAttribute>("renderTimeSeconds")) renderSeconds += t->value();
    const Imath::Box2i dw = h.dataWindow();
    if (dw.min.x < 0 || dw.min.y < 0 || dw.max.x >= int(width) || dw.max.y >= int(height))
      throw Error(name + ": its pixels lie outside the whole image");
    for (int y = dw.min.y; y <= dw.max.y; ++y)
      for (int x = dw.min.x; x <= dw.max.x; ++x) {
        int32_t& o = owner[size_t(y) * width + size_t(x)];
        if (o >= 0)
          throw Error(name + ": overlaps " + tiles[size_t(o)].string() + " at pixel (" + std::to_string(x) + ", " +
                      std::to_string(y) + "): a tile given twice, or tiles of different splits");
        o = int32_t(i);
      }
  }
  // Uncovered rows, as ranges, name what is missing.
  std::string missing;
  for (uint32_t y = 0; y < height;) {
    auto uncovered = [&](uint32_t row) {
      return std::any_of(owner.begin() + ptrdiff_t(size_t(row) * width), owner.begin() + ptrdiff_t(size_t(row + 1) * width),
                         [](int32_t o) { return o < 0; });
    };
    if (!uncovered(y)) {
      ++y;
      continue;
    }
    uint32_t end = y;
    while (end + 1 < height && uncovered(end + 1))
      ++end;
    missing += (missing.empty() ? "" : ", ") + (end == y ? std::to_string(y) : std::to_string(y) + "-" + std::to_string(end));
    y = end + 1;
  }
  if (!missing.empty())
    throw Error("merge: no tile covers pixels in rows " + missing + " of the " + std::to_string(width) + "x" +
                std::to_string(height) + " image: a tile is missing");

  // Every channel in its own type, each tile read into the whole image's buffers at its place.
  std::map<std::string, std::vector<char>> buffers;
  Imf::FrameBuffer fb;
  for (auto c = first.channels().begin(); c != first.channels().end(); ++c) {
    const size_t bytes = bytesOf(c.channel().type);
    auto& buf = buffers[c.name()];
    buf.resize(size_t(width) * height * bytes);
    fb.insert(c.name(), Imf::Slice(c.channel().type, buf.data(), bytes, bytes * width));
  }
  for (size_t i = 0; i < files.size(); ++i) {
    try {
      files[i]->setFrameBuffer(fb);
      files[i]->readPixels(files[i]->header().dataWindow().min.y, files[i]->header().dataWindow().max.y);
    } catch (const std::exception& e) {
      throw Error(tiles[i].string() + ": cannot read its pixels: " + e.what());
    }
  }
  Imf::Header header = first;
  header.dataWindow() = display;
  header.erase("shadelabTile");
  header.erase("shadelabRegion");
  header.insert("renderTimeSeconds", Imf::DoubleAttribute(renderSeconds));
  header.insert("shadelabMergedTiles", Imf::DoubleAttribute(double(files.size())));
  {
    OutputWriter writer(out);
    WriterStream stream(writer);
    try {
      Imf::OutputFile file(stream, header);
      file.setFrameBuffer(fb);
      file.writePixels(int(height));
    } catch (const std::exception& e) {
      throw Error(stream.error().empty() ? out.string() + ": cannot write the EXR file: " + e.what() : stream.error());
    }
    stream.finish();
    writer.commit();
  }

  MergedImage merged{width, height, std::vector<float>(size_t(width) * height * 4, 0.0f)};
  const char* names[4] = {"R", "G", "B", "A"};
  for (int k = 0; k < 4; ++k) {
    const auto it = buffers.find(names[k]);
    if (it == buffers.end()) continue;
    const Imf::Channel* ch = first.channels().findChannel(names[k]);
    for (size_t p = 0; p < size_t(width) * height; ++p) {
      float v = 0.0f;
      if (ch->type == Imf::HALF) {
        half hv;
        std::memcpy(&hv, it->second.data() + p * 2, 2);
        v = float(hv);
      } else if (ch->type == Imf::FLOAT) {
        std::memcpy(&v, it->second.data() + p * 4, 4);
      }
      merged.rgba[p * 4 + size_t(k)] = v;
    }
  }
  return merged;
}

}  // namespace shadelab
