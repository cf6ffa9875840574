install_man('sdgc.1', 'sdgc-scene.5', 'sdgc-dataset.5', 'sdgc-merge.1')
install_man('sdgc-eval.1', 'sdgc-coco.1', 'sdgc-yolo.1', 'sdgc-preview.1', 'sdgc-report.1', 'sdgc-split.1',
  'sdgc-bench.1')
