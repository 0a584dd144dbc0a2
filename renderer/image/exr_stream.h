// OpenEXR's output through an OutputWriter (image/atomic_file.h), for exr.cpp and exr_merge.cpp.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include <OpenEXR/ImfIO.h>

#include "error.h"
#include "image/atomic_file.h"

namespace shadelab {

// OpenEXR's output through an OutputWriter. OpenEXR seeks back to fill in the line offsets, from
// OutputFile's destructor, which swallows errors: the first failure is kept here and rethrown by
// finish(). A FIFO cannot seek, so its file is assembled in memory and written at the end.
class WriterStream final : public Imf::OStream {
public:
  explicit WriterStream(OutputWriter& out) : Imf::OStream(out.target().c_str()), out_(out) {}

  void write(const char c[], int n) override
  {
    if (!error_.empty()) throw Error(error_);
    try {
      if (out_.seekable()) {
        out_.writeAt(pos_, c, size_t(n));
      } else {
        if (buffer_.size() < pos_ + size_t(n)) buffer_.resize(pos_ + size_t(n));
        std::memcpy(buffer_.data() + pos_, c, size_t(n));
      }
    } catch (const std::exception& e) {
      error_ = e.what();
      throw;
    }
    pos_ += uint64_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }

  void finish()
  {
    if (!error_.empty()) throw Error(error_);
    if (!out_.seekable()) out_.write(buffer_.data(), buffer_.size());
  }
  const std::string& error() const { return error_; }

private:
  OutputWriter& out_;
  uint64_t pos_ = 0;
  std::string error_;
  std::vector<char> buffer_;
};

}  // namespace shadelab
