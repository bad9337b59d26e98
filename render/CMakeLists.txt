# microbed::render — placeholder until the renderer lands (owned by the renderer work).
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(microbed_render STATIC ${RENDER_SOURCES})
add_library(microbed::render ALIAS microbed_render)
target_include_directories(microbed_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microbed_render PUBLIC microbed::core)
