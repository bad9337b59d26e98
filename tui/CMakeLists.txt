# microbed::tui — placeholder until the dashboard lands (owned by the dashboard work).
file(GLOB TUI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(microbed_tui STATIC ${TUI_SOURCES})
add_library(microbed::tui ALIAS microbed_tui)
target_include_directories(microbed_tui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microbed_tui PUBLIC microbed::core)
