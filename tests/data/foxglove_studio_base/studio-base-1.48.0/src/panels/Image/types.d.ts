import type { PinholeCameraModel } from "@foxglove/den/image";
import type { Time } from "@foxglove/studio";
import type { CameraInfo, Color, ImageMarker, Point2D } from "../../types/Messages";
export type DefaultConfig = {
    cameraTopic: string;
    enabledMarkerTopics: string[];
    synchronize: boolean;
};
export type Config = DefaultConfig & {
    flipHorizontal?: boolean;
    flipVertical?: boolean;
    maxValue?: number;
    minValue?: number;
    mode?: ZoomMode;
    pan?: {
        x: number;
        y: number;
    };
    rotation?: number;
    smooth?: boolean;
    transformMarkers: boolean;
    zoom?: number;
    zoomPercentage?: number;
};
export type PanZoom = {
    x: number;
    y: number;
    scale: number;
};
export type ZoomMode = "fit" | "fill" | "other";
export type Dimensions = {
    width: number;
    height: number;
};
export type RawMarkerData = {
    markers: readonly Annotation[];
    transformMarkers: boolean;
    cameraInfo?: CameraInfo;
};
export type RenderOptions = {
    imageSmoothing?: boolean;
    minValue?: number;
    maxValue?: number;
    resizeCanvas?: boolean;
};
export type RenderGeometry = {
    flipVertical: boolean;
    flipHorizontal: boolean;
    panZoom: PanZoom;
    rotation: number;
    viewport: Dimensions;
    zoomMode: ZoomMode;
};
export type RenderArgs = {
    imageMessage?: NormalizedImageMessage;
    geometry: RenderGeometry;
    options?: RenderOptions;
    rawMarkerData: RawMarkerData;
};
export type PixelData = {
    color: {
        r: number;
        g: number;
        b: number;
        a: number;
    };
    position: {
        x: number;
        y: number;
    };
    markerIndex?: number;
    marker?: ImageMarker;
};
export type RenderableCanvas = HTMLCanvasElement | OffscreenCanvas;
export type RenderDimensions = Dimensions & {
    transform: DOMMatrix;
};
export type MarkerData = {
    markers: readonly Annotation[];
    originalWidth?: number;
    originalHeight?: number;
    cameraModel?: PinholeCameraModel;
};
export type CircleAnnotation = {
    type: "circle";
    stamp: Time;
    fillColor?: Color;
    outlineColor?: Color;
    radius: number;
    thickness: number;
    position: Point2D;
};
export type PointsAnnotation = {
    type: "points";
    stamp: Time;
    style: "points" | "polygon" | "line_strip" | "line_list";
    points: readonly Point2D[];
    outlineColors: readonly Color[];
    outlineColor?: Color;
    thickness: number;
    fillColor?: Color;
};
export type TextAnnotation = {
    type: "text";
    stamp: Time;
    position: Point2D;
    text: string;
    textColor: Color;
    backgroundColor?: Color;
    fontSize: number;
    padding: number;
};
export type Annotation = CircleAnnotation | PointsAnnotation | TextAnnotation;
export type RawImageMessage = {
    type: "raw";
    stamp: {
        sec: number;
        nsec: number;
    };
    width: number;
    height: number;
    is_bigendian: boolean;
    encoding: string;
    step: number;
    data: Uint8Array;
};
export type CompressedImageMessage = {
    type: "compressed";
    stamp: {
        sec: number;
        nsec: number;
    };
    format: string;
    data: Uint8Array;
};
export type NormalizedImageMessage = RawImageMessage | CompressedImageMessage;
