function [fig, target] = qc_example_figure(name)
% QC_EXAMPLE_FIGURE  A figure on screen, or an invisible one saved to a file.
%   [FIG, TARGET] = QC_EXAMPLE_FIGURE(NAME) opens a figure. When env
%   QUARTERCAR_PLOT_DIR is set, or there is no display, the figure is
%   invisible and TARGET is the PNG file NAME.png in QUARTERCAR_PLOT_DIR
%   (default: the current folder) to which QC_EXAMPLE_SAVE writes it;
%   otherwise TARGET is ''.
  plot_dir = getenv('QUARTERCAR_PLOT_DIR');
  no_display = isunix() && ~ismac() && isempty(getenv('DISPLAY')) && ...
               isempty(getenv('WAYLAND_DISPLAY'));
  if isempty(plot_dir) && ~no_display
    fig = figure();
    target = '';
    return;
  end
  if isempty(plot_dir)
    plot_dir = pwd();
  end
  fig = figure('visible', 'off');
  target = fullfile(plot_dir, [name '.png']);
end
