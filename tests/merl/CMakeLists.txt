# Measured BRDFs in the MERL format (issue #17): round trips of generated tables through the
# evaluator, renders on both renderers, bad files on the CLI. Each test writes full-size tables
# (about 35 MB each) to a temporary folder and removes them.
shadelab_add_gtest(test_merl test_merl_eval.cpp test_merl_cli.cpp merl_writer.cpp)
