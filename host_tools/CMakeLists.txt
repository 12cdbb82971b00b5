add_subdirectory(editor)  # the `appfab editor` web server (docs/editor.md), used by appfab/
add_subdirectory(appfab)
