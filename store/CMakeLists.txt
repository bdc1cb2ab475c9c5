# populated by its module
