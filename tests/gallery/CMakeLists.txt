# tools/gallery (docs/gallery.md) at its tiny size: every image written, each a valid PNG, exactly
# the set worked out from `shadelab brdfs` and the fixed entries in check_gallery.sh. On lavapipe
# (2 cores): 20-35 s with a cold Mesa shader cache (the machine busy), 7 s warm.
add_test(NAME Gallery.WritesEveryImageAtTinySize
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_gallery.sh ${PROJECT_SOURCE_DIR}/tools/gallery
          $<TARGET_FILE:shadelab> ${CMAKE_CURRENT_BINARY_DIR}/gallery-tiny)
set_tests_properties(Gallery.WritesEveryImageAtTinySize PROPERTIES
  TIMEOUT 120
  ENVIRONMENT "MESA_SHADER_CACHE_DIR=${PROJECT_BINARY_DIR}/mesa-shader-cache"
  REQUIRED_FILES "${PROJECT_SOURCE_DIR}/tools/gallery;$<TARGET_FILE:shadelab>")

# A failing shadelab command stops the script with its message (a stand-in binary; no device).
add_test(NAME Gallery.StopsWhenShadelabFails
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_gallery_fails.sh ${PROJECT_SOURCE_DIR}/tools/gallery
          ${CMAKE_CURRENT_SOURCE_DIR}/fake_shadelab.sh ${CMAKE_CURRENT_BINARY_DIR}/gallery-fails)
set_tests_properties(Gallery.StopsWhenShadelabFails PROPERTIES TIMEOUT 30
  REQUIRED_FILES "${PROJECT_SOURCE_DIR}/tools/gallery")
