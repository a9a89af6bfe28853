# The paper's cases 1-3 and Table I, replayed (bench/paper_cases.cpp); writes docs/paper-cases.md
# with `build/bin/paper_cases --out docs/paper-cases.md`. Included from bench/CMakeLists.txt.
add_executable(paper_cases paper_cases.cpp)
target_link_libraries(paper_cases PRIVATE pingpong_engine pingpong_options)
