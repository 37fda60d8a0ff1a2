# ASan + UBSan for the whole build (MOCAP_SANITIZE=ON). UBSan findings abort so tests fail on them.
if(MOCAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
