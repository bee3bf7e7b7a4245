import * as THREE from "three";
import { PointCloud } from "@foxglove/schemas";
import { SettingsTreeAction } from "@foxglove/studio";
import { LayerSettingsPointExtension } from "./pointExtensionUtils";
import type { RosObject, RosValue } from "../../../players/types";
import { BaseUserData, Renderable } from "../Renderable";
import { Renderer } from "../Renderer";
import { SceneExtension } from "../SceneExtension";
import { SettingsTreeEntry } from "../SettingsManager";
import { PointCloud2 } from "../ros";
type LayerSettingsPointClouds = LayerSettingsPointExtension & {
    stixelsEnabled: boolean;
};
type PointCloudUserData = BaseUserData & {
    settings: LayerSettingsPointClouds;
    topic: string;
    pointCloud: PointCloud | PointCloud2;
    originalMessage: Record<string, RosValue> | undefined;
    material: THREE.PointsMaterial;
    pickingMaterial: THREE.ShaderMaterial;
    instancePickingMaterial: THREE.ShaderMaterial;
    stixelMaterial: THREE.LineBasicMaterial;
};
export declare class PointCloudRenderable extends Renderable<PointCloudUserData> {
    pickableInstances: boolean;
    private pointsHistory;
    private stixelsHistory;
    constructor(topic: string, renderer: Renderer, userData: PointCloudUserData);
    dispose(): void;
    details(): Record<string, RosValue>;
    instanceDetails(instanceId: number): Record<string, RosValue> | undefined;
    updatePointCloud(this: PointCloudRenderable, pointCloud: PointCloud | PointCloud2, originalMessage: RosObject | undefined, settings: LayerSettingsPointClouds, receiveTime: bigint): void;
    startFrame(currentTime: bigint, renderFrameId: string, fixedFrameId: string): void;
    private invalidError;
    private _validatePointCloud;
    private _validateFoxglovePointCloud;
    private _validateRosPointCloud;
    private _getPointCloudFieldReaders;
    private _minMaxColorValues;
    private _updatePointCloudBuffers;
}
export declare class PointClouds extends SceneExtension<PointCloudRenderable> {
    private fieldsByTopic;
    constructor(renderer: Renderer);
    settingsNodes(): SettingsTreeEntry[];
    startFrame(currentTime: bigint, renderFrameId: string, fixedFrameId: string): void;
    handleSettingsAction: (action: SettingsTreeAction) => void;
    private handleFoxglovePointCloud;
    private handleRosPointCloud;
    private handlePointCloud;
}
export declare function createStixelMaterial(settings: LayerSettingsPointClouds): THREE.LineBasicMaterial;
export {};
