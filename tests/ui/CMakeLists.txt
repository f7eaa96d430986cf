# The viewer's UI model (what the overlay shows and does) and --renderer auto's chooser, driven
# without a window or GL.
fluidcast_test(test_ui_model
  SOURCES test_viewer_model.cpp test_renderer_chooser.cpp
  LIBS fluidcast::ui_model
  LABELS unit)
