textures: {a: {type: image, path: /nonexistent.png}}
