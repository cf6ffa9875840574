install_man('sdgc.1', 'sdgc-scene.5', 'sdgc-merge.1')
