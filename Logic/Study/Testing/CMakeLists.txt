# The study's truth, answers and scores against hand-computed tables, the patterns on a
# synthetic grid (milliseconds).
neuroglow_add_logic_test(NeuroGlowStudyTests
  SOURCES StudyScoreTest.cxx AnswerLogTest.cxx StudyManifestTest.cxx StudyPatternsTest.cxx
  LIBS NeuroGlowStudy NeuroGlowStudyMake)
target_include_directories(NeuroGlowStudyTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
# `study make` on the real Colin27 T1 (4 pairs, small views), checked with nibabel and the
# images' pixels; then `score` and the bad inputs. Renders: Xvfb, one render test at a time.
add_test(NAME CLI.StudyMakeStimuliDifferByTheirSetsShiftAndScoreCountsTheAnswers
  COMMAND ${PROJECT_SOURCE_DIR}/Testing/Scripts/with-xvfb.sh /usr/bin/python3
    ${CMAKE_CURRENT_SOURCE_DIR}/study_make_cli_test.py $<TARGET_FILE:neuroglow> ${NEUROGLOW_DATA_DIR})
set_tests_properties(CLI.StudyMakeStimuliDifferByTheirSetsShiftAndScoreCountsTheAnswers
  PROPERTIES RESOURCE_LOCK xvfb TIMEOUT 300)
