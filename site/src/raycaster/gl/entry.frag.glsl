#version 300 es
// Depth only: the nearest face's depth is all the raycaster reads.
precision mediump float;

void main() {}
