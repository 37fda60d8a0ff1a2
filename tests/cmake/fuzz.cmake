# A short run of the CLI mutation fuzzer (fuzz/mutate_cli.py, issue 16): mutants of four corpus
# files through every command that reads BVH and writes BVH, glTF, .npy or PNG; no crash, hang,
# stray exit code, unnamed failure, invalid output or leftover temporary. The long run
# (bench/fuzz_cli.sh, 5,000 mutants and more) is reported in docs/robustness.md. The sanitizer
# build runs each command about ten times slower, so it runs fewer mutants with a longer hang
# limit. Skips (77) without the corpus.
set(_fz_corpus ${MOCAP_SHARED_DATA_DIR}/corpus)
set(_fz_seeds ${_fz_corpus}/zzzark_semi_mst/t.bvh ${_fz_corpus}/assimp/01_01.bvh
              ${_fz_corpus}/bvh_toolbox/source__walk01.bvh ${_fz_corpus}/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh)
set(_fz_present)
foreach(_s IN LISTS _fz_seeds)
  if(EXISTS ${_s})
    list(APPEND _fz_present ${_s})
  endif()
endforeach()
if(MOCAP_SANITIZE)
  set(_fz_args --mutants 24 --timeout 120)
else()
  set(_fz_args --mutants 120 --timeout 20)
endif()
if(_fz_present)
  add_test(NAME cli_mutation_fuzz_short
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/fuzz/mutate_cli.py --mocap $<TARGET_FILE:mocap_cli>
                   ${_fz_args} --seed 7 --max-seed-bytes 40000 --keep ${CMAKE_BINARY_DIR}/test-tmp/mutants-failed
                   ${_fz_present})
else()
  add_test(NAME cli_mutation_fuzz_short
           COMMAND sh -c "echo 'corpus not found under ${_fz_corpus}: skipped'; exit 77")
endif()
set_tests_properties(cli_mutation_fuzz_short PROPERTIES LABELS cli SKIP_RETURN_CODE 77 TIMEOUT 600)
