# Header-only vocabulary the sweep and the fitter share without knowing each
# other: the protocol keywords (dst/common/protocol.hpp).
add_library(dst_common INTERFACE)
target_include_directories(dst_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
