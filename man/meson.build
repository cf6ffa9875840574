install_man('sdgc.1', 'sdgc-scene.5')
