# Integration tests (pipelines end to end) are added with the pipelines.
