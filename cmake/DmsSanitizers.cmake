# DMS_SANITIZE=ON builds every target (ours and the tests) with ASan + UBSan.
if(DMS_SANITIZE)
  set(_dms_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${_dms_san})
  add_link_options(-fsanitize=address,undefined)
endif()
