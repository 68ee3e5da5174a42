neuroglow_add_logic_test(NeuroGlowActivityTests
  SOURCES ActivityTest.cxx NoiseAutocorrelationTest.cxx
  LIBS NeuroGlowActivity)
target_include_directories(NeuroGlowActivityTests PRIVATE ${PROJECT_SOURCE_DIR}/Logic/Core/Testing)
# Against independent implementations (scikit-learn, an SVD reference), through the CLI.
add_test(NAME Activity.CcaMatchesScikitLearnAndAnSvdReference
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cca_vs_sklearn.py $<TARGET_FILE:neuroglow>)
# Restricted CCA (the default map) against a brute force over non-negative spatial weights, through the CLI.
add_test(NAME Activity.RestrictedCcaMatchesABruteForce
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/restricted_cca_brute_force.py $<TARGET_FILE:neuroglow>)
# An event-related events.tsv run (CNR 1) is detected by the GLM and the CCA (AUC >= 0.9).
add_test(NAME Activity.EventRelatedRunIsDetectedByGlmAndCca
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/event_related_detection.py $<TARGET_FILE:neuroglow> ${NEUROGLOW_DATA_DIR})
