import * as THREE from "three";
import { PointCloud } from "@foxglove/schemas";
import { SettingsTreeNode, Topic } from "@foxglove/studio";
import { DynamicBufferGeometry } from "../DynamicBufferGeometry";
import { BaseUserData, Renderable } from "../Renderable";
import { Renderer } from "../Renderer";
import { BaseSettings } from "../settings";
import { Pose } from "../transforms";
import { LaserScanMaterial } from "./LaserScans";
import { ColorModeSettings } from "./pointClouds/colors";
import { PointCloud2 } from "../ros";
export type LayerSettingsPointExtension = BaseSettings & ColorModeSettings & {
    pointSize: number;
    pointShape: "circle" | "square";
    decayTime: number;
};
export declare const DEFAULT_POINT_SETTINGS: LayerSettingsPointExtension;
export declare const POINT_CLOUD_REQUIRED_FIELDS: string[];
export declare const POINT_SHAPE_OPTIONS: {
    label: string;
    value: string;
}[];
/**
 * Creates settings node for Point cloud and scan topics
 * @param topic - topic to get settings node for
 * @param messageFields - message fields or required fields for the topic
 * @param config - current topic settings
 * @param defaultSettings - (optional) default settings to use
 * @returns  - settings node for the topic
 */
export declare function pointSettingsNode(topic: Topic, messageFields: string[], config: Partial<LayerSettingsPointExtension>, defaultSettings?: LayerSettingsPointExtension): SettingsTreeNode;
/**
 * Selects optimal color field for settings given point cloud message
 * @param output - settings object to apply auto selection of colorfield to
 * @param pointCloud - point cloud message
 * @param { supportsPackedRgbModes } - whether or not the point cloud message supports packed rgb modes
 * @returns - changes output object to have desired color field selected
 */
export declare function autoSelectColorField(output: LayerSettingsPointExtension, pointCloud: PointCloud | PointCloud2, { supportsPackedRgbModes }: {
    supportsPackedRgbModes: boolean;
}): void;
/**
 * Creates a THREE.Points object for a point cloud and scan messages
 * @param topic - topic name string for naming geometry
 * @param usage - THREE draw usage (ex: THREE.StaticDrawUsage)
 * @returns
 */
export declare function createGeometry(topic: string, usage: THREE.Usage): DynamicBufferGeometry;
type Material = THREE.PointsMaterial | LaserScanMaterial;
type Points = THREE.Points<DynamicBufferGeometry, Material>;
export declare function pointCloudColorEncoding<T extends LayerSettingsPointExtension>(settings: T): "srgb" | "linear";
export declare function createPoints(topic: string, pose: Pose, geometry: DynamicBufferGeometry, material: Material, pickingMaterial: THREE.Material, instancePickingMaterial: THREE.Material | undefined): Points;
export declare function pointCloudMaterial<T extends LayerSettingsPointExtension>(settings: T): THREE.PointsMaterial;
export declare function createPickingMaterial<T extends LayerSettingsPointExtension>(settings: T): THREE.ShaderMaterial;
export declare function createInstancePickingMaterial<T extends LayerSettingsPointExtension>(settings: T): THREE.ShaderMaterial;
/**
 * Class that handles lifecycle of 3d object history over the decay time
 * This class encapsulates the functionality of showing the history of an object within a specified decay time.
 * Meant to be extensible for all kinds of renderables that need to show old points over decay time.
 * See LaserScansRenderable and PointCloudsRenderable for examples.
 */
type RenderObjectHistoryUserData = BaseUserData & {
    topic: string;
    settings: LayerSettingsPointExtension;
    material: THREE.Material;
    pickingMaterial: THREE.Material;
};
type ThreeObject = THREE.Points<DynamicBufferGeometry> | THREE.LineSegments<DynamicBufferGeometry>;
type HistoryEntry = {
    receiveTime: bigint;
    messageTime: bigint;
    object3d: ThreeObject;
};
export declare class RenderObjectHistory<ParentRenderable extends Renderable<RenderObjectHistoryUserData>> {
    history: HistoryEntry[];
    private renderable;
    private renderer;
    constructor({ initial, renderer, parentRenderable, }: {
        initial: HistoryEntry;
        renderer: Renderer;
        parentRenderable: ParentRenderable;
    });
    addHistoryEntry(entry: HistoryEntry): void;
    updateMaterial(material: THREE.Material): void;
    updateHistoryFromCurrentTime(currentTime: bigint): void;
    updatePoses(currentTime: bigint, renderFrameId: string, fixedFrameId: string): void;
    latest(): {
        receiveTime: bigint;
        messageTime: bigint;
        object3d: ThreeObject;
    } | undefined;
    clearHistory(): void;
    dispose(): void;
}
export {};
