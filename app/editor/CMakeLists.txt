# the editor (issue 8)
