neuroglow_add_logic_test(NeuroGlowActivityTests
  SOURCES ActivityTest.cxx
  LIBS NeuroGlowActivity)
target_include_directories(NeuroGlowActivityTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
# Against independent implementations (scikit-learn, an SVD reference), through the CLI.
add_test(NAME Activity.CcaMatchesScikitLearnAndAnSvdReference
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cca_vs_sklearn.py $<TARGET_FILE:neuroglow>)
