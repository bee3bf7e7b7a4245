import { SettingsTreeAction } from "@foxglove/studio";
import type { RosValue } from "../../../players/types";
import { Axis } from "./Axis";
import { RenderableArrow } from "./markers/RenderableArrow";
import { RenderableSphere } from "./markers/RenderableSphere";
import { BaseUserData, Renderable } from "../Renderable";
import { Renderer } from "../Renderer";
import { PartialMessage, SceneExtension } from "../SceneExtension";
import { SettingsTreeEntry } from "../SettingsManager";
import { Marker, PoseWithCovarianceStamped, PoseStamped, ColorRGBA } from "../ros";
import { BaseSettings } from "../settings";
type DisplayType = "axis" | "arrow";
export type LayerSettingsPose = BaseSettings & {
    type: DisplayType;
    axisScale: number;
    arrowScale: [number, number, number];
    color: string;
    showCovariance: boolean;
    covarianceColor: string;
};
export type PoseUserData = BaseUserData & {
    settings: LayerSettingsPose;
    topic: string;
    poseMessage: PoseStamped | PoseWithCovarianceStamped;
    originalMessage: Record<string, RosValue>;
    axis?: Axis;
    arrow?: RenderableArrow;
    sphere?: RenderableSphere;
};
export declare class PoseRenderable extends Renderable<PoseUserData> {
    dispose(): void;
    details(): Record<string, RosValue>;
}
export declare class Poses extends SceneExtension<PoseRenderable> {
    constructor(renderer: Renderer);
    settingsNodes(): SettingsTreeEntry[];
    handleSettingsAction: (action: SettingsTreeAction) => void;
    private handlePoseStamped;
    private handlePoseInFrame;
    private handlePoseWithCovariance;
    private addPose;
    private _updatePoseRenderable;
}
export declare function createArrowMarker(arrowScale: [number, number, number], color: ColorRGBA): Marker;
export declare function normalizePoseStamped(pose: PartialMessage<PoseStamped>): PoseStamped;
export {};
