# apps/: command-line programs and the allocating file loaders (mapfix::io).
