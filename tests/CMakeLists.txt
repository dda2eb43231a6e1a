find_package(GTest REQUIRED)
include(GoogleTest)

# Tier 1: GoogleTest, one file per header.
file(GLOB NATIVE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/native/*.cpp)
add_executable(segrefine_tests ${NATIVE_TESTS})
target_link_libraries(segrefine_tests PRIVATE segrefine_core GTest::gtest GTest::gtest_main)
target_include_directories(segrefine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/native)
gtest_discover_tests(segrefine_tests DISCOVERY_TIMEOUT 60)

# Tier 2: pytest under Blender's Python, on the built module (no bpy).
add_test(NAME python_tests
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python_tests PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}:${PROJECT_BINARY_DIR}/addon;SEGREFINE_BUILD=${PROJECT_BINARY_DIR}")
# The bad-input suite alone (python_tests runs it too): ctest -R bad_input.
add_test(NAME python_bad_input_tests
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_bad_input.py)
set_tests_properties(python_bad_input_tests PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}:${PROJECT_BINARY_DIR}/addon;SEGREFINE_BUILD=${PROJECT_BINARY_DIR}")

# Tier 3: pytest inside blender -b, on the staged add-on.
add_test(NAME blender_tests
  COMMAND ${SEGREFINE_BLENDER} -b --factory-startup -noaudio --python-exit-code 1
          --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_pytest.py -- ${CMAKE_CURRENT_SOURCE_DIR}/blender)
set_tests_properties(blender_tests PROPERTIES
  ENVIRONMENT "SEGREFINE_ADDON_PATH=${PROJECT_BINARY_DIR}/addon;SEGREFINE_BUILD=${PROJECT_BINARY_DIR}")

# Tier 3b: the modal run in Blender's real interface under Xvfb (progress, live preview, Esc, undo, no text cut off,
# results, redo, Auto-segment's Esc) and a screenshot of the sidebar panel; docs/img's pictures of the add-on come
# from tests/blender/ui_screenshots.py (docs/addon.md, "Pictures").
find_program(SEGREFINE_XVFB_RUN xvfb-run)
if(SEGREFINE_XVFB_RUN)
  add_test(NAME blender_ui_tests
    COMMAND ${SEGREFINE_XVFB_RUN} -a -s "-screen 0 1280x800x24"
            ${SEGREFINE_BLENDER} --factory-startup -noaudio --enable-event-simulate
            --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/ui_modal.py -- --screenshot ${PROJECT_BINARY_DIR}/panel.png)
  set_tests_properties(blender_ui_tests PROPERTIES TIMEOUT 600
    ENVIRONMENT "SEGREFINE_ADDON_PATH=${PROJECT_BINARY_DIR}/addon")
endif()

# Tier 3c: segrefine.cut's undo step in Blender's real interface under Xvfb (ed.undo needs a window).
if(SEGREFINE_XVFB_RUN)
  add_test(NAME blender_ui_cut_tests
    COMMAND ${SEGREFINE_XVFB_RUN} -a -s "-screen 0 1280x800x24"
            ${SEGREFINE_BLENDER} --factory-startup -noaudio --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/ui_cut.py)
  set_tests_properties(blender_ui_cut_tests PROPERTIES TIMEOUT 300
    ENVIRONMENT "SEGREFINE_ADDON_PATH=${PROJECT_BINARY_DIR}/addon")
endif()
