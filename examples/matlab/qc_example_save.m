function qc_example_save(fig, target)
% QC_EXAMPLE_SAVE  Write the figure to TARGET (from QC_EXAMPLE_FIGURE) if it has one.
  if ~isempty(target)
    print(fig, '-dpng', target);
    fprintf('plot written to %s\n', target);
    close(fig);
  end
end
