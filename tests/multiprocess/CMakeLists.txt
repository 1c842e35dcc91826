# multi-process tests
