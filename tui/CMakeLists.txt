# microbed::tui — the live ncurses dashboard (`microbed explore`), see docs/TUI.md.
# Pure parts (layout, grid, widgets, screen composition, saving, the simulation thread) do not
# touch the terminal and are unit-tested in tests/tui_*.cpp; app.cpp owns the terminal.
set(CURSES_NEED_WIDE TRUE)
set(CURSES_NEED_NCURSES TRUE)
find_package(Curses REQUIRED)

add_library(microbed_tui STATIC
  grid.cpp layout.cpp widgets.cpp screen.cpp compare_screen.cpp sim.cpp save.cpp record.cpp app.cpp)
add_library(microbed::tui ALIAS microbed_tui)
target_include_directories(microbed_tui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(microbed_tui PRIVATE ${CURSES_INCLUDE_DIRS})
target_compile_options(microbed_tui PRIVATE ${CURSES_CFLAGS})
target_link_libraries(microbed_tui
  PUBLIC microbed::core
  PRIVATE ${CURSES_LIBRARIES} Threads::Threads nlohmann_json::nlohmann_json)
# Snapshot PNGs through the renderer when it is built (key p); otherwise p says so.
if(TARGET microbed_render)
  target_link_libraries(microbed_tui PRIVATE microbed::render)
  target_compile_definitions(microbed_tui PRIVATE MICROBED_TUI_HAVE_RENDER=1)
endif()
