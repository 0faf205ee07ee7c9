# The CLI client (issue 5) is built here.
