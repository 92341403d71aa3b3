"""The paper's experiments (section III) as library functions: each writes JSON, a CSV with
one row per trial and a PNG figure through the command line."""
