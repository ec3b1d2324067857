"""kt_cosserat_sim's Python modules, shared by the workspace's Python tools (output_file: how they write files;
input_file: how they read them)."""
