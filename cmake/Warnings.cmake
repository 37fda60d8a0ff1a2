# Project warnings, applied per target so that third-party headers (included as SYSTEM) stay quiet.
add_library(mocap_warnings INTERFACE)
target_compile_options(mocap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                       -Wcast-align -Woverloaded-virtual)
if(MOCAP_WERROR)
  target_compile_options(mocap_warnings INTERFACE -Werror)
endif()
