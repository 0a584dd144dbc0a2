# Split renders: tiles and regions against the whole image, merge's checks, frames of a sequence.
shadelab_add_gtest(test_tiles test_tiles.cpp)
