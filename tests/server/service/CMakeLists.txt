# service_test: Settings, MatchService and TrainingService over a real temp-file Store.
pingpong_test(service_test SOURCES service_test.cpp LIBS pingpong_service)
target_compile_definitions(service_test PRIVATE
                           PINGPONG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# requests_test: the pure decoders of the match, training and set_strategy requests.
pingpong_test(requests_test SOURCES requests_test.cpp LIBS pingpong_service)

# attribution_test: a realtime match whose strategy and objectives change mid-match: the stored
# rallies and /api/stats say what played each rally (issue 18, schema/0004_attribution.sql).
pingpong_test(attribution_test SOURCES attribution_test.cpp LIBS pingpong_service)
